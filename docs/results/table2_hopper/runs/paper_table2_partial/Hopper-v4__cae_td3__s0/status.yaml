state: running
step: 208000
total_steps: 1000000
steps_per_s: 27.8849
last_eval_return: 726.92
last_eval_step: 205000
