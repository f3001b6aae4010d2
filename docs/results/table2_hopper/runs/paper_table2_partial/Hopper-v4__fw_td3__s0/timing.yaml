# wall-clock breakdown of the last session (not deterministic; metrics.csv is); cpu_s: the
# process's CPU seconds in it (all threads), which time spent waiting for a shared core leaves out
steps: 75000
wall_s: 579.235
steps_per_s: 129.481
cpu_s: 358.251
env_s: 11.383
act_s: 5.88214
sample_s: 18.5666
update_s: 535.498
eval_s: 5.30942
checkpoint_s: 2.23517
