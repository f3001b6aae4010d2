state: running
step: 112000
total_steps: 1000000
steps_per_s: 15.9373
last_eval_return: 145.995
last_eval_step: 110000
