state: running
step: 654000
total_steps: 1000000
steps_per_s: 89.4354
last_eval_return: 3544.47
last_eval_step: 650000
