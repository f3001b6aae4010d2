# A one-core and a two-core run (train.critic_threads: 2), 300 steps each: the Slurm test's
# one-array-per-cpu-count case.
experiment: mixed_cores
env: {id: Pendulum-v1, obs: position}
train: {total_steps: 300, start_steps: 100, batch_size: 32, checkpoint_every: 300, log_every: 100}
eval: {every: 300, episodes: 1}
sweep:
  seeds: [0]
  axes:
    task:
      - {algo.name: td3}
      - {algo.name: fw_td3, train.critic_threads: 2}
  slurm: {mem: 1G, time: "00:10:00"}
