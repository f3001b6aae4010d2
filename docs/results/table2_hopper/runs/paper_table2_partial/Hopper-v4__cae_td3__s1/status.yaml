state: running
step: 266000
total_steps: 1000000
steps_per_s: 40.7088
last_eval_return: 682.921
last_eval_step: 265000
