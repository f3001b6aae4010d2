state: interrupted
step: 683313
total_steps: 1000000
steps_per_s: 45.7342
last_eval_return: 2461.83
last_eval_step: 680000
