state: running
step: 917000
total_steps: 1000000
steps_per_s: 212.32
last_eval_return: 901.748
last_eval_step: 915000
