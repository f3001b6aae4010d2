state: finished
step: 1000000
total_steps: 1000000
steps_per_s: 87.4231
last_eval_return: 3605.58
last_eval_step: 1000000
