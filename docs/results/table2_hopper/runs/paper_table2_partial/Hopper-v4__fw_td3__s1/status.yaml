state: running
step: 987000
total_steps: 1000000
steps_per_s: 91.6137
last_eval_return: 624.488
last_eval_step: 985000
