state: running
step: 209000
total_steps: 1000000
steps_per_s: 37.4715
last_eval_return: 321.909
last_eval_step: 205000
