state: running
step: 111000
total_steps: 1000000
steps_per_s: 15.8602
last_eval_return: 429.283
last_eval_step: 110000
