state: running
step: 339000
total_steps: 1000000
steps_per_s: 21.297
last_eval_return: 253.644
last_eval_step: 335000
