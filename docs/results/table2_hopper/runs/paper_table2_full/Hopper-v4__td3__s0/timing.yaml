# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the
# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out
steps: 75000
wall_s: 566.304
steps_per_s: 132.438
cpu_s: 345.929
env_s: 9.69333
act_s: 5.67425
sample_s: 14.9584
update_s: 517.113
eval_s: 16.1569
checkpoint_s: 2.32181
