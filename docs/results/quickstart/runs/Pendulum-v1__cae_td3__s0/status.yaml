state: finished
step: 20000
total_steps: 20000
steps_per_s: 65.1112
last_eval_return: -159.707
last_eval_step: 20000
