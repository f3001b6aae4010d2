# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 100000
wall_s: 1140.95
steps_per_s: 87.646
env_s: 0.670444
act_s: 6.55661
sample_s: 8.62996
update_s: 1120.46
eval_s: 3.8595
checkpoint_s: 0.346924
