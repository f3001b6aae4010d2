# The README's main job (./scripts/run.sh): CAE-TD3 against FW-TD3 on Pendulum-v1 with
# position-only observations (cos θ, sin θ: the angular velocity must be inferred from the
# history), 2 seeds each, 20,000 steps per run: ~7 minutes once built, one run per core on 2 cores.
# The paper's budget for this task is 100,000 steps (experiments/paper/table2_partial.yaml).
#   caerl sweep experiments/quickstart.yaml            # runs/quickstart/<run>/
#   caerl report runs/quickstart                       # runs/quickstart/report/results.md, curves_position.png
experiment: quickstart
env: {id: Pendulum-v1, obs: position}
train: {total_steps: 20000, checkpoint_every: 5000}   # start_steps auto: 1000 for the pendulums
eval: {every: 1000, episodes: 10}
sweep:
  seeds: [0, 1]
  axes:
    algo.name: [cae_td3, fw_td3]
