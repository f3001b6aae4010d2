state: running
step: 662000
total_steps: 1000000
steps_per_s: 107.234
last_eval_return: 3273.87
last_eval_step: 660000
