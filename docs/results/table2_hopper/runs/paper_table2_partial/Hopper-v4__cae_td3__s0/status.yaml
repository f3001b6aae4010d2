state: running
step: 237000
total_steps: 1000000
steps_per_s: 31.994
last_eval_return: 751.309
last_eval_step: 235000
