state: running
step: 44000
total_steps: 1000000
steps_per_s: 224.247
last_eval_return: 211.179
last_eval_step: 40000
