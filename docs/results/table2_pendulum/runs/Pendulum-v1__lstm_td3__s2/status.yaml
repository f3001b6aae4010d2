state: finished
step: 100000
total_steps: 100000
steps_per_s: 76.2203
last_eval_return: -144.89
last_eval_step: 100000
