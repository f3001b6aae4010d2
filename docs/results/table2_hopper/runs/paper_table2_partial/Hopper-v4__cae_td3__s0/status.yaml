state: running
step: 441000
total_steps: 1000000
steps_per_s: 50.8065
last_eval_return: 845.537
last_eval_step: 440000
