state: interrupted
step: 75906
total_steps: 100000
steps_per_s: 7.43229
last_eval_return: -136.603
last_eval_step: 75000
