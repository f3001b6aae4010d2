state: running
step: 266000
total_steps: 1000000
steps_per_s: 41.6358
last_eval_return: 690.707
last_eval_step: 265000
