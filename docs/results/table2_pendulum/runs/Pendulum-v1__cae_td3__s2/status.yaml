state: finished
step: 100000
total_steps: 100000
steps_per_s: 58.1347
last_eval_return: -136.11
last_eval_step: 100000
