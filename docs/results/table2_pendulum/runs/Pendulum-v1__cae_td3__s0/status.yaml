state: finished
step: 100000
total_steps: 100000
steps_per_s: 64.6974
last_eval_return: -157.74
last_eval_step: 100000
