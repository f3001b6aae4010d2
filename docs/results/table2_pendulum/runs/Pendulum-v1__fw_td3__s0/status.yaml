state: finished
step: 100000
total_steps: 100000
steps_per_s: 145.649
last_eval_return: -157.168
last_eval_step: 100000
