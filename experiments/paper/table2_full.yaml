# CAE-TD3 paper, Table 2 (bottom) and Fig. 4: full observability.
# cae_td3_fo, td3, lstm_td3 x Ant-v4, Pendulum-v1, Hopper-v4, Walker2d-v4 (+ InvertedPendulum-v4,
# an extra column) x 5 seeds; 1,000,000 steps, 100,000 for the pendulums. cae_td3_fo runs its
# preset N = 3 on every env (the paper does not give Table 2's N; see table2_partial.yaml).
#   caerl sweep experiments/paper/table2_full.yaml [--backend slurm]       # 75 runs
#   caerl report runs/paper_table2_full
experiment: paper_table2_full
env: {obs: full}
train: {total_steps: 1000000, checkpoint_every: 50000}
eval: {every: 5000, episodes: 10}
sweep:
  seeds: 5
  axes:
    algo.name: [cae_td3_fo, td3, lstm_td3]
    task:
      - {env.id: Ant-v4}
      - {env.id: Pendulum-v1, train.total_steps: 100000, eval.every: 1000}
      - {env.id: Hopper-v4}
      - {env.id: Walker2d-v4}
      - {env.id: InvertedPendulum-v4, train.total_steps: 100000, eval.every: 1000}
  slurm: {cpus: 1, mem: 4G, time: "72:00:00"}
