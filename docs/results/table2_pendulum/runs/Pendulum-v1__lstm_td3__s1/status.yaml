state: finished
step: 100000
total_steps: 100000
steps_per_s: 70.6145
last_eval_return: -153.817
last_eval_step: 100000
