state: running
step: 378000
total_steps: 1000000
steps_per_s: 44.0417
last_eval_return: 667.408
last_eval_step: 375000
