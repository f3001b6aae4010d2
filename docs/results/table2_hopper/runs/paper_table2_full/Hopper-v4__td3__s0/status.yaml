state: running
step: 283000
total_steps: 1000000
steps_per_s: 124.532
last_eval_return: 821.648
last_eval_step: 280000
