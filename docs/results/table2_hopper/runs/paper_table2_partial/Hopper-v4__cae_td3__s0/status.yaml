state: running
step: 123000
total_steps: 1000000
steps_per_s: 13.9171
last_eval_return: 285.739
last_eval_step: 120000
