# CAE-TD3 paper, Table 3: parameter counts and training time on Hopper-v4, position only.
# Five seeds per algorithm at the full 1,000,000 steps, like every paper artefact; `caerl report`
# prints the parameters (the paper's counting rule and the total), the measured steps/s (pooled
# over the seeds, with their range), the projected hours per 1M steps and the paper's V100 hours. `--only '*__s0'`
# times one seed per algorithm. The Table 2 runs give the same table; this file runs the four alone.
# For a quick projection run a fraction of one seed: --budget 0.02 --only '*__s0' (20,000 steps).
# CAE-TD3 (and FW-TD3) can use two cores per run: caerl train with --set train.critic_threads=2
# (docs/performance.md); lstm_td3 and rmf refuse it, so it is not set here for the whole sweep.
#   caerl sweep experiments/paper/table3_cost.yaml
#   caerl report runs/paper_table3_cost
experiment: paper_table3_cost
env: {id: Hopper-v4, obs: position}
train: {total_steps: 1000000, checkpoint_every: 50000}
eval: {every: 5000, episodes: 10}
sweep:
  seeds: [0, 1, 2, 3, 4]
  axes:
    algo.name: [cae_td3, rmf, lstm_td3, fw_td3]
  slurm: {cpus: 1, mem: 4G, time: "72:00:00"}
