state: finished
step: 100000
total_steps: 100000
steps_per_s: 64.5828
last_eval_return: -265.678
last_eval_step: 100000
