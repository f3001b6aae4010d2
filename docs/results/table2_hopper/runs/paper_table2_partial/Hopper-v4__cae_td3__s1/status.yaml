state: running
step: 322000
total_steps: 1000000
steps_per_s: 23.0946
last_eval_return: 554.066
last_eval_step: 320000
