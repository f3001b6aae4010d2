state: running
step: 412000
total_steps: 1000000
steps_per_s: 18.6033
last_eval_return: 901.771
last_eval_step: 410000
