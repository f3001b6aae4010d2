# CAE-TD3 paper, Fig. 5: the history length N of CAE-TD3 on Ant-v4 and Walker2d-v4, position only,
# N in {1, 3, 5, 7}, 5 seeds, 1,000,000 steps. Runs are named <env>__cae_td3__history-N__s<seed>;
# the report draws one line per N.
#   caerl sweep experiments/paper/fig5_history_length.yaml [--backend slurm]   # 40 runs
#   caerl report runs/paper_fig5_history_length
experiment: paper_fig5_history_length
env: {obs: position}
algo: {name: cae_td3}
train: {total_steps: 1000000, checkpoint_every: 50000}
eval: {every: 5000, episodes: 10}
sweep:
  seeds: 5
  axes:
    env.id: [Ant-v4, Walker2d-v4]
    algo.history: [1, 3, 5, 7]
  slurm: {cpus: 1, mem: 4G, time: "72:00:00"}
