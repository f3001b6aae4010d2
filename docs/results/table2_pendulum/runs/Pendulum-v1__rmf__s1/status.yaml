state: finished
step: 100000
total_steps: 100000
steps_per_s: 2.22253
last_eval_return: -144.04
last_eval_step: 100000
