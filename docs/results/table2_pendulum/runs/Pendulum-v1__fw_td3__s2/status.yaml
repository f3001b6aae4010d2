state: finished
step: 100000
total_steps: 100000
steps_per_s: 254.774
last_eval_return: -137.527
last_eval_step: 100000
