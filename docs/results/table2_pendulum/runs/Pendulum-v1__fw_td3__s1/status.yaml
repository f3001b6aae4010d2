state: finished
step: 100000
total_steps: 100000
steps_per_s: 252.922
last_eval_return: -151.794
last_eval_step: 100000
