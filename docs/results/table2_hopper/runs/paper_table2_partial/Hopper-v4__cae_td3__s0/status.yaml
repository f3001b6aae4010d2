state: running
step: 253000
total_steps: 1000000
steps_per_s: 42.8888
last_eval_return: 839.517
last_eval_step: 250000
