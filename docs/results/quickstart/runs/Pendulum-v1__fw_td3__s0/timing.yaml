# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 20000
wall_s: 117.52
steps_per_s: 170.184
env_s: 0.176031
act_s: 1.58729
sample_s: 1.46732
update_s: 113.203
eval_s: 0.870707
checkpoint_s: 0.135496
