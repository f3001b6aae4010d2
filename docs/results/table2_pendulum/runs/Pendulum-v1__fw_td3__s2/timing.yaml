# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 100000
wall_s: 381.933
steps_per_s: 261.826
env_s: 0.495406
act_s: 4.62046
sample_s: 6.62679
update_s: 366.913
eval_s: 2.77836
checkpoint_s: 0.242896
