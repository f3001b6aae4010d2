state: running
step: 201000
total_steps: 1000000
steps_per_s: 39.825
last_eval_return: 345.312
last_eval_step: 200000
