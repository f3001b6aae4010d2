state: running
step: 441000
total_steps: 1000000
steps_per_s: 51.2993
last_eval_return: 697.93
last_eval_step: 440000
