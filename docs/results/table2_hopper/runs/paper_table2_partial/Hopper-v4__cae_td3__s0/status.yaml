state: running
step: 377000
total_steps: 1000000
steps_per_s: 44.4845
last_eval_return: 668.408
last_eval_step: 375000
