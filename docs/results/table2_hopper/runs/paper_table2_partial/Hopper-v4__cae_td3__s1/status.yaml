state: running
step: 403000
total_steps: 1000000
steps_per_s: 43.7959
last_eval_return: 810.179
last_eval_step: 400000
