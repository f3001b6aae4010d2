state: running
step: 527000
total_steps: 1000000
steps_per_s: 141.76
last_eval_return: 3251.36
last_eval_step: 525000
