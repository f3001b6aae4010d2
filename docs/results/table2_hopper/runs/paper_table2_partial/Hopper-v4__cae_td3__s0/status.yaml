state: running
step: 505000
total_steps: 1000000
steps_per_s: 48.4907
last_eval_return: 1209.97
last_eval_step: 505000
