state: running
step: 650000
total_steps: 1000000
steps_per_s: 103.525
last_eval_return: 847.756
last_eval_step: 650000
