# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 48813
wall_s: 2713.99
steps_per_s: 17.9857
env_s: 0.453316
act_s: 13.9338
sample_s: 3.98216
update_s: 2685.32
eval_s: 9.43647
checkpoint_s: 0.580788
