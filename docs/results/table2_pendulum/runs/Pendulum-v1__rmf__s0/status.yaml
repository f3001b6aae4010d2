state: interrupted
step: 36025
total_steps: 100000
steps_per_s: 4.58436
last_eval_return: -143.673
last_eval_step: 36000
