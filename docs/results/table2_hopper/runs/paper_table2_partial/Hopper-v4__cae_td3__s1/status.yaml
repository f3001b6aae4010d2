state: running
step: 25000
total_steps: 1000000
steps_per_s: 0
last_eval_return: 19.4307
last_eval_step: 25000
