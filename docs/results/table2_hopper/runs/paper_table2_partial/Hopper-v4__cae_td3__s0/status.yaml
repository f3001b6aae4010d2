state: running
step: 403000
total_steps: 1000000
steps_per_s: 44.5824
last_eval_return: 233.146
last_eval_step: 400000
