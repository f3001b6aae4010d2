state: running
step: 787000
total_steps: 1000000
steps_per_s: 280.879
last_eval_return: 3409.53
last_eval_step: 785000
