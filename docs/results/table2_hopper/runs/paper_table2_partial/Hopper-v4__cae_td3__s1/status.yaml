state: running
step: 201000
total_steps: 1000000
steps_per_s: 35.9817
last_eval_return: 345.312
last_eval_step: 200000
