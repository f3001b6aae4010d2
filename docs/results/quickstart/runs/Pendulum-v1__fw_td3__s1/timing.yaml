# wall-clock breakdown of the last session (not deterministic; metrics.csv is)
steps: 20000
wall_s: 115.453
steps_per_s: 173.23
env_s: 0.159685
act_s: 1.5229
sample_s: 1.35071
update_s: 111.268
eval_s: 0.921914
checkpoint_s: 0.15702
