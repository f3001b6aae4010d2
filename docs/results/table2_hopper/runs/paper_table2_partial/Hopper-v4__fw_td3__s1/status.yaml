state: running
step: 38000
total_steps: 1000000
steps_per_s: 258.974
last_eval_return: 76.3359
last_eval_step: 35000
