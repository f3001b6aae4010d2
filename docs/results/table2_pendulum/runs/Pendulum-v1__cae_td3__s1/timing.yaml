# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 72353
wall_s: 1129.09
steps_per_s: 64.0806
env_s: 0.505365
act_s: 16.698
sample_s: 7.95735
update_s: 1094.42
eval_s: 8.83777
checkpoint_s: 0.40502
