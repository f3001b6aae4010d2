state: running
step: 201000
total_steps: 1000000
steps_per_s: 37.0005
last_eval_return: 794.243
last_eval_step: 200000
