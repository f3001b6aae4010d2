state: running
step: 506000
total_steps: 1000000
steps_per_s: 47.5711
last_eval_return: 867.121
last_eval_step: 505000
