state: running
step: 926000
total_steps: 1000000
steps_per_s: 187.408
last_eval_return: 2496.18
last_eval_step: 925000
