state: finished
step: 100000
total_steps: 100000
steps_per_s: 7.50957
last_eval_return: -157.823
last_eval_step: 100000
