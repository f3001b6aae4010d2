state: finished
step: 1000000
total_steps: 1000000
steps_per_s: 208.941
last_eval_return: 1049.99
last_eval_step: 1000000
