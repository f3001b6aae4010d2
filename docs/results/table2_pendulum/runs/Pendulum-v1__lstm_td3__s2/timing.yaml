# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 100000
wall_s: 1205.05
steps_per_s: 82.9839
env_s: 0.632158
act_s: 18.5704
sample_s: 5.44634
update_s: 1163.24
eval_s: 16.2809
checkpoint_s: 0.663719
