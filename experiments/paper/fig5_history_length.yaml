# CAE-TD3 paper, Fig. 5 (Sec. V.D, "Effect of History Length"): the history length N of CAE-TD3
# on Ant-v4 and Walker2d-v4, position only, 5 seeds, 1,000,000 steps. N = past steps: the window
# holds N + 1 observations (docs/algorithms/cae_td3.md). The set N in {1, 3, 5, 7} is ours: the
# paper's text names N = 3 (best on Ant) and N = 5 (best on Walker) only. Runs are named
# <env>__cae_td3__history-N__s<seed>; the report draws one line per N. The paper smooths Fig. 5
# with "a moving average with a window size of 5": --smooth 5 (ours counts evaluations, one per
# 5,000 steps; the paper does not say what its 5 counts).
#   caerl sweep experiments/paper/fig5_history_length.yaml [--backend slurm]   # 40 runs
#   caerl report runs/paper_fig5_history_length --smooth 5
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
