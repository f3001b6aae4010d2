state: interrupted
step: 681649
total_steps: 1000000
steps_per_s: 44.9733
last_eval_return: 841.934
last_eval_step: 680000
