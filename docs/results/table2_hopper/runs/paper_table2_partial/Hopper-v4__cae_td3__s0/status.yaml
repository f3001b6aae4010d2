state: running
step: 477000
total_steps: 1000000
steps_per_s: 34.6976
last_eval_return: 862.5
last_eval_step: 475000
