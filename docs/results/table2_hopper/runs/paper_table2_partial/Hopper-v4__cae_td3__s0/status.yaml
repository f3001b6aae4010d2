state: running
step: 338000
total_steps: 1000000
steps_per_s: 20.6834
last_eval_return: 932.577
last_eval_step: 335000
