state: interrupted
step: 72808
total_steps: 100000
steps_per_s: 7.68445
last_eval_return: -157.524
last_eval_step: 72000
