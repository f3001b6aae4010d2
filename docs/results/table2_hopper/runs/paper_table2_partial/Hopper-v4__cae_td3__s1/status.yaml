state: running
step: 323000
total_steps: 1000000
steps_per_s: 8.28529
last_eval_return: 554.066
last_eval_step: 320000
