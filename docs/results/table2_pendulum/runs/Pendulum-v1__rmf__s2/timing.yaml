# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the
# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out
steps: 24094
wall_s: 6356.17
steps_per_s: 3.79065
cpu_s: 3463.99
env_s: 0.488205
act_s: 8.79973
sample_s: 4.11645
update_s: 6339.05
eval_s: 3.33659
checkpoint_s: 0.165578
