state: interrupted
step: 12709
total_steps: 100000
steps_per_s: 4.80267
last_eval_return: -145.948
last_eval_step: 12000
