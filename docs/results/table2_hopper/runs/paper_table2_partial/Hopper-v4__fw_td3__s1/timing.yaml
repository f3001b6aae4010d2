# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the
# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out
steps: 963938
wall_s: 9253.13
steps_per_s: 104.174
cpu_s: 4646.51
env_s: 237.813
act_s: 138.714
sample_s: 393.837
update_s: 8380.79
eval_s: 67.8594
checkpoint_s: 19.0853
