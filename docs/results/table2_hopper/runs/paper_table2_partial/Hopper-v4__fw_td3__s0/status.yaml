state: running
step: 513000
total_steps: 1000000
steps_per_s: 209.552
last_eval_return: 285.277
last_eval_step: 510000
