state: running
step: 351000
total_steps: 1000000
steps_per_s: 32.7742
last_eval_return: 883.272
last_eval_step: 350000
