state: running
step: 200000
total_steps: 1000000
steps_per_s: 34.2076
last_eval_return: 794.243
last_eval_step: 200000
