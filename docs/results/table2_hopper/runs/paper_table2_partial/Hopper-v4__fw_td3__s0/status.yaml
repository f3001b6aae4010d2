state: running
step: 924000
total_steps: 1000000
steps_per_s: 3.08185
last_eval_return: 934.045
last_eval_step: 920000
