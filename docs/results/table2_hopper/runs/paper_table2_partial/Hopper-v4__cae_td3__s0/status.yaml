state: running
step: 223000
total_steps: 1000000
steps_per_s: 2.73889
last_eval_return: 710.208
last_eval_step: 220000
