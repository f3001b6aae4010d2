# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the
# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out
steps: 27192
wall_s: 6492.74
steps_per_s: 4.18806
cpu_s: 3875.29
env_s: 0.528909
act_s: 9.61219
sample_s: 4.04094
update_s: 6474.54
eval_s: 3.60446
checkpoint_s: 0.166229
