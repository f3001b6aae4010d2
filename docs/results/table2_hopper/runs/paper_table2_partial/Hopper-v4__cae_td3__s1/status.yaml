state: running
step: 477000
total_steps: 1000000
steps_per_s: 39.363
last_eval_return: 818.826
last_eval_step: 475000
