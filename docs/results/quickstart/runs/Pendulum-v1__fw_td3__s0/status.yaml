state: finished
step: 20000
total_steps: 20000
steps_per_s: 154.873
last_eval_return: -153.802
last_eval_step: 20000
