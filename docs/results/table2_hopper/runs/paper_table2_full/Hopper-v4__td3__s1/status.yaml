state: running
step: 994000
total_steps: 1000000
steps_per_s: 108.314
last_eval_return: 3597.44
last_eval_step: 990000
