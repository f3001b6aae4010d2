# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the
# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out
steps: 957612
wall_s: 9187.92
steps_per_s: 104.225
cpu_s: 4578.74
env_s: 222.05
act_s: 132.254
sample_s: 382.188
update_s: 8171.61
eval_s: 245.507
checkpoint_s: 22.6523
