state: interrupted
step: 53662
total_steps: 100000
steps_per_s: 4.21279
last_eval_return: -137.009
last_eval_step: 53000
