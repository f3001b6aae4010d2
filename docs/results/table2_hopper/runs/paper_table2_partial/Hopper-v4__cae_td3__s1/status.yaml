state: running
step: 223000
total_steps: 1000000
steps_per_s: 2.74679
last_eval_return: 429.759
last_eval_step: 220000
