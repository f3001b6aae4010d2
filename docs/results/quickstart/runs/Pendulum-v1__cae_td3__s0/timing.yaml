# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 20000
wall_s: 270.937
steps_per_s: 73.8179
env_s: 0.131144
act_s: 3.8799
sample_s: 1.28875
update_s: 263.17
eval_s: 2.38777
checkpoint_s: 0.151243
