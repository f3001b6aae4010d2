state: running
step: 351000
total_steps: 1000000
steps_per_s: 43.3991
last_eval_return: 701.439
last_eval_step: 350000
