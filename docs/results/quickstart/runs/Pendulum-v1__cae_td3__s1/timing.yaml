# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 20000
wall_s: 290.95
steps_per_s: 68.7402
env_s: 0.150107
act_s: 4.61907
sample_s: 1.27395
update_s: 282.318
eval_s: 2.50659
checkpoint_s: 0.159765
