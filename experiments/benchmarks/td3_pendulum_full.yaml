# Learning benchmark: TD3 on Pendulum-v1, full observation, 20,000 steps.
# Target: mean evaluation return above -250 by 20,000 steps on most seeds.
#   caerl train experiments/benchmarks/td3_pendulum_full.yaml --set seed=S
experiment: bench_td3_pendulum
env: {id: Pendulum-v1, obs: full}
algo: {name: td3}
train: {total_steps: 20000, checkpoint_every: 5000}   # start_steps auto: 1000 for the pendulums
eval: {every: 1000, episodes: 10}
