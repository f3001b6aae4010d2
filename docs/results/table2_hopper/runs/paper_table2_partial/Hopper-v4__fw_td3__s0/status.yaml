state: running
step: 779000
total_steps: 1000000
steps_per_s: 261.837
last_eval_return: 825
last_eval_step: 775000
