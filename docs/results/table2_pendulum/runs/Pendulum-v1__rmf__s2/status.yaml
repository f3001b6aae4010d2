state: finished
step: 100000
total_steps: 100000
steps_per_s: 6.31151
last_eval_return: -134.33
last_eval_step: 100000
