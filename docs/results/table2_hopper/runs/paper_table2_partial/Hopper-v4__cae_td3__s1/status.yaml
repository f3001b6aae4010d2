state: running
step: 34000
total_steps: 1000000
steps_per_s: 21.4831
last_eval_return: 97.0715
last_eval_step: 30000
