state: interrupted
step: 72204
total_steps: 100000
steps_per_s: 7.54848
last_eval_return: -149.396
last_eval_step: 72000
