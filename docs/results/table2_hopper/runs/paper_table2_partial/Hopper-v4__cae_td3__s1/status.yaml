state: running
step: 175000
total_steps: 1000000
steps_per_s: 15.8322
last_eval_return: 485.622
last_eval_step: 175000
