# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 48206
wall_s: 684.373
steps_per_s: 70.4382
env_s: 0.326377
act_s: 11.1843
sample_s: 3.39729
update_s: 659.9
eval_s: 8.90111
checkpoint_s: 0.464076
