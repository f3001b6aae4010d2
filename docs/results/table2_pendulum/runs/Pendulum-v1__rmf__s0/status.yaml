state: interrupted
step: 53112
total_steps: 100000
steps_per_s: 4.77766
last_eval_return: -167.828
last_eval_step: 53000
