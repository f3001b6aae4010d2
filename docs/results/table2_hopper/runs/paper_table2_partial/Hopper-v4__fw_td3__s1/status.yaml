state: finished
step: 1000000
total_steps: 1000000
steps_per_s: 87.6048
last_eval_return: 593.053
last_eval_step: 1000000
