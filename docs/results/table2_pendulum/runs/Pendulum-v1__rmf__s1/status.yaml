state: interrupted
step: 35369
total_steps: 100000
steps_per_s: 4.1028
last_eval_return: -157.987
last_eval_step: 35000
