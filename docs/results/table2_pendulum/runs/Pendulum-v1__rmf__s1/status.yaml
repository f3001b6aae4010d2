state: interrupted
step: 51822
total_steps: 100000
steps_per_s: 1.33828
last_eval_return: -150.48
last_eval_step: 51000
