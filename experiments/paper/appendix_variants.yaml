# CAE-TD3 paper, appendix: the three variants against CAE-TD3 (variant 0, the main design) on
# Pendulum-v1 (100,000 steps) and Ant-v4 (1,000,000 steps), position only, 5 seeds.
#   variant 1: one shared encoder over the concatenated observation-action history
#   variant 2: the actor emits N+1 actions; the critic sees actor-generated history actions
#   variant 3: variant 2 with the actor emitting a_t only
# (docs/algorithms/cae_td3.md). The paper shows variants 1 and 3 on Pendulum only and variant 2 on
# both envs; running every variant on both is ours. Runs are named <env>__cae_td3__variant-K__s<seed>.
#   caerl sweep experiments/paper/appendix_variants.yaml [--backend slurm]     # 40 runs
#   caerl report runs/paper_appendix_variants
experiment: paper_appendix_variants
env: {obs: position}
algo: {name: cae_td3}
train: {total_steps: 1000000, checkpoint_every: 50000}
eval: {every: 5000, episodes: 10}
sweep:
  seeds: 5
  axes:
    task:
      - {env.id: Pendulum-v1, train.total_steps: 100000, eval.every: 1000}
      - {env.id: Ant-v4}
    algo.cae.variant: [0, 1, 2, 3]
  slurm: {cpus: 1, mem: 4G, time: "72:00:00"}
