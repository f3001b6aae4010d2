state: running
step: 33000
total_steps: 1000000
steps_per_s: 21.4867
last_eval_return: 93.9607
last_eval_step: 30000
