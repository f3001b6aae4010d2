state: running
step: 321000
total_steps: 1000000
steps_per_s: 22.8707
last_eval_return: 756.086
last_eval_step: 320000
