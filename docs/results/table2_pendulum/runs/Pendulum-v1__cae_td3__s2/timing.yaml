# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 100000
wall_s: 1520.18
steps_per_s: 65.7817
env_s: 0.661635
act_s: 22.3703
sample_s: 10.2567
update_s: 1474.32
eval_s: 11.8553
checkpoint_s: 0.473989
