# Two tiny real runs for the sweep tests (local and Slurm): TD3 and FW-TD3 on Pendulum-v1
# position-only, 400 steps each (a few seconds).
experiment: tiny_sweep
env: {id: Pendulum-v1, obs: position}
train: {total_steps: 400, start_steps: 100, batch_size: 32, checkpoint_every: 200, log_every: 100}
eval: {every: 200, episodes: 2}
sweep:
  seeds: [0]
  axes:
    algo.name: [td3, fw_td3]
  slurm: {cpus: 1, mem: 2G, time: "00:10:00"}
