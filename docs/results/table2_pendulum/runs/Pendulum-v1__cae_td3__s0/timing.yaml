# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 100000
wall_s: 1696.22
steps_per_s: 58.9546
env_s: 0.804124
act_s: 25.8855
sample_s: 10.814
update_s: 1643.77
eval_s: 14.1577
checkpoint_s: 0.52492
