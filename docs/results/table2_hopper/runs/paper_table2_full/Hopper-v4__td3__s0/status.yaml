state: finished
step: 1000000
total_steps: 1000000
steps_per_s: 164.111
last_eval_return: 3537.18
last_eval_step: 1000000
