state: running
step: 317000
total_steps: 1000000
steps_per_s: 45.8682
last_eval_return: 788.207
last_eval_step: 315000
