state: running
step: 933000
total_steps: 1000000
steps_per_s: 3.09019
last_eval_return: 1862.87
last_eval_step: 930000
