state: running
step: 253000
total_steps: 1000000
steps_per_s: 42.8194
last_eval_return: 614.608
last_eval_step: 250000
