state: running
step: 412000
total_steps: 1000000
steps_per_s: 18.8992
last_eval_return: 640.461
last_eval_step: 410000
