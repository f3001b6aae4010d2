state: running
step: 648000
total_steps: 1000000
steps_per_s: 101.172
last_eval_return: 645.335
last_eval_step: 645000
