# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the
# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out
steps: 27796
wall_s: 6374.8
steps_per_s: 4.36029
cpu_s: 3997.59
env_s: 0.583815
act_s: 10.1533
sample_s: 4.36344
update_s: 6355.05
eval_s: 4.16096
checkpoint_s: 0.228385
