state: interrupted
step: 12789
total_steps: 100000
steps_per_s: 4.85856
last_eval_return: -236.253
last_eval_step: 12000
