state: running
step: 237000
total_steps: 1000000
steps_per_s: 35.3028
last_eval_return: 575.401
last_eval_step: 235000
