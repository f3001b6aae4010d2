state: finished
step: 20000
total_steps: 20000
steps_per_s: 159.134
last_eval_return: -150.003
last_eval_step: 20000
