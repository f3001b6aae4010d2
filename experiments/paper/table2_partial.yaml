# CAE-TD3 paper, Table 2 (top) and Fig. 2: partial observability (position sensors only).
# cae_td3, rmf, fw_td3, lstm_td3 x Ant-v4, Pendulum-v1, Hopper-v4, Walker2d-v4 x 5 seeds, at the
# paper's budgets: 1,000,000 steps, 100,000 for Pendulum. The paper's "Pendulum-v4" is
# Pendulum-v1 (the only pendulum with negative returns; docs/experiments.md). InvertedPendulum-v4
# (position-only, 100,000 steps) is an extra column the paper does not have.
# History length: cae_td3 runs its preset N = 3 (four observations) on every env, our choice: the
# paper does not give Table 2's N, and one N for the whole table, at Fig. 5's optimum for Ant, is
# used rather than a per-env pick. Fig. 5 finds N = 5 best on Walker; the Walker2d-v4 N = 5 runs of
# fig5_history_length.yaml (same budget, evaluations, seeds) give that cell at N = 5.
# Hyperparameters: each algorithm's preset (docs/experiments.md, "The paper's artefacts").
#   caerl sweep experiments/paper/table2_partial.yaml [--backend slurm]    # 100 runs
#   caerl report runs/paper_table2_partial
experiment: paper_table2_partial
env: {obs: position}
train: {total_steps: 1000000, checkpoint_every: 50000}
eval: {every: 5000, episodes: 10}
sweep:
  seeds: 5
  axes:
    algo.name: [cae_td3, rmf, fw_td3, lstm_td3]
    task:
      - {env.id: Ant-v4}
      - {env.id: Pendulum-v1, train.total_steps: 100000, eval.every: 1000}
      - {env.id: Hopper-v4}
      - {env.id: Walker2d-v4}
      - {env.id: InvertedPendulum-v4, train.total_steps: 100000, eval.every: 1000}
  slurm: {cpus: 1, mem: 4G, time: "72:00:00"}
