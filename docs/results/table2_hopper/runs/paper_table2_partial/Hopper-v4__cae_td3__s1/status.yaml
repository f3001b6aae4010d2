state: running
step: 124000
total_steps: 1000000
steps_per_s: 14.1071
last_eval_return: 1103.55
last_eval_step: 120000
