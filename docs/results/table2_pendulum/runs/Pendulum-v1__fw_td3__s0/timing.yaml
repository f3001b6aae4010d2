# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 100000
wall_s: 601.06
steps_per_s: 166.373
env_s: 0.853203
act_s: 7.82612
sample_s: 10.2845
update_s: 576.856
eval_s: 4.20475
checkpoint_s: 0.46847
