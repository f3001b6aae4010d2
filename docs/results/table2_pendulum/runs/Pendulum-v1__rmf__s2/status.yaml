state: interrupted
step: 32478
total_steps: 100000
steps_per_s: 4.62792
last_eval_return: -136.26
last_eval_step: 32000
