# The CAE-TD3 paper's reference values: `caerl report` prints them beside a sweep's own, and
# `caerl params` beside its parameter counts. Compiled into the binary (src/report/paper.cpp).
# The paper's "Pendulum-v4" is Pendulum-v1 (docs/experiments.md).

# Table 2: average return, [mean, std] over seeds, by observation class, algorithm and env
table2:
  position:
    cae_td3: {Ant-v4: [2520.99, 317.59], Pendulum-v1: [-157.70, 11.77], Hopper-v4: [981.17, 66.70], Walker2d-v4: [1907.39, 168.27]}
    rmf: {Ant-v4: [1676.61, 171.34], Pendulum-v1: [-178.69, 22.1], Hopper-v4: [802.22, 48.14], Walker2d-v4: [1970.68, 179.72]}
    fw_td3: {Ant-v4: [725.27, 165.50], Pendulum-v1: [-160.70, 10.44], Hopper-v4: [591.22, 16.10], Walker2d-v4: [303.45, 23.34]}
    lstm_td3: {Ant-v4: [1203.98, 98.37], Pendulum-v1: [-391.33, 31.56], Hopper-v4: [536.28, 17.10], Walker2d-v4: [679.70, 35.53]}
  full:
    cae_td3_fo: {Ant-v4: [4586.06, 97.39], Pendulum-v1: [-187.78, 94.27], Hopper-v4: [2302.01, 104.85], Walker2d-v4: [3903.26, 210.47]}
    td3: {Ant-v4: [3239.46, 219.17], Pendulum-v1: [-154.79, 7.34], Hopper-v4: [3073.67, 111.13], Walker2d-v4: [3326.81, 265.54]}
    lstm_td3: {Ant-v4: [3856.28, 106.30], Pendulum-v1: [-146.91, 7.82], Hopper-v4: [3136.92, 112.05], Walker2d-v4: [3383.26, 125.47]}

# Table 3 (Hopper-v4, position only): parameters by the paper's rule (actor + one critic; ~ where
# the paper gives "NA") and training hours on one V100
table3:
  cae_td3: {params: 200231, hours: 6.48}
  rmf: {params: 199104, hours: 7.78}
  lstm_td3: {params: 150658, hours: 4.92}
  fw_td3: {params: ~, hours: 1.83}

# the paper's column (env) and row (algorithm) orders; a report puts others after them, in order
# of appearance
env_order: [Ant-v4, Pendulum-v1, Hopper-v4, Walker2d-v4, InvertedPendulum-v4]
algo_order: [cae_td3, cae_td3_fo, rmf, fw_td3, td3, lstm_td3]
