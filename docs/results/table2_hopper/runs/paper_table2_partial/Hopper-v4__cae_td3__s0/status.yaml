state: running
step: 173000
total_steps: 1000000
steps_per_s: 15.2335
last_eval_return: 502.347
last_eval_step: 170000
