state: running
step: 318000
total_steps: 1000000
steps_per_s: 44.9424
last_eval_return: 656.903
last_eval_step: 315000
