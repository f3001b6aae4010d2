state: finished
step: 100000
total_steps: 100000
steps_per_s: 67.3219
last_eval_return: -139.052
last_eval_step: 100000
