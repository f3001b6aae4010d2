state: finished
step: 20000
total_steps: 20000
steps_per_s: 64.9844
last_eval_return: -530.776
last_eval_step: 20000
