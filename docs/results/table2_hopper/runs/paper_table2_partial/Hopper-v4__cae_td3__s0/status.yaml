state: running
step: 323000
total_steps: 1000000
steps_per_s: 44.2413
last_eval_return: 756.086
last_eval_step: 320000
