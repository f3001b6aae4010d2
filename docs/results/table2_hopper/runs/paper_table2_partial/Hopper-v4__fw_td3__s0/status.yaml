state: running
step: 269000
total_steps: 1000000
steps_per_s: 125.152
last_eval_return: 506.341
last_eval_step: 265000
