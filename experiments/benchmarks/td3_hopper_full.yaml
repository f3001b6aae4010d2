# Learning benchmark: TD3 on Hopper-v4, full observation, 200,000 steps.
# Target: learns to hop (evaluation return > 1,000) within 200,000 steps.
#   caerl train experiments/benchmarks/td3_hopper_full.yaml --set seed=S
experiment: bench_td3_hopper
env: {id: Hopper-v4, obs: full}
algo: {name: td3}
train: {total_steps: 200000, checkpoint_every: 25000}  # start_steps auto: 25,000
eval: {every: 5000, episodes: 10}
