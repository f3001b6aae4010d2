# run seed; every random stream is derived from it; >= 0
seed: 0
# experiment name: runs/<experiment>/<env>__<algo>__s<seed>/; a name of letters, digits, '_', '.', '-'
experiment: paper_table2_partial

# environment and observation model
env:
  # environment id, Gymnasium's verbatim (caerl envs); one of: Hopper-v4, Walker2d-v4, Ant-v4, InvertedPendulum-v4, Pendulum-v1
  id: Hopper-v4
  # observation model: full|position|velocity[+flicker:P][+noise:S][+missing:P]
  obs: position
  # directory of the MJCF assets (empty: $CAERL_ASSETS or built-in)
  assets: ""

# algorithm and its hyperparameters
algo:
  # algorithm id (caerl algos); one of: td3, fw_td3, cae_td3, cae_td3_fo, lstm_td3, rmf
  name: cae_td3
  # hidden layer sizes of the actor and critic MLPs; each > 0
  hidden: [256, 256]
  # history length N (the agent sees the last N+1 observations); -1: algorithm default; in [-1, 10000]
  history: 3
  # discount factor; in [0, 1]
  gamma: 0.99
  # Polyak averaging rate of the target networks; in (0, 1]
  tau: 0.005
  # Adam learning rate of the actor; > 0
  actor_lr: 0.0003
  # Adam learning rate of the critics; > 0
  critic_lr: 0.0003
  # std of the target policy smoothing noise; >= 0
  policy_noise: 0.2
  # clip of the target policy smoothing noise; >= 0
  noise_clip: 0.5
  # critic updates per actor and target update; in [1, 1000000]
  policy_delay: 2
  # std of the Gaussian exploration noise; >= 0
  exploration_noise: 0.1
  # weight of mean_b sum_k u^2 over the actor's tanh pre-activations u in the actor loss (keeps the tanh out of saturation; not rmf); >= 0
  policy_pre_activation_weight: 0.001
  # CAE history encoder (cae_td3, cae_td3_fo)
  cae:
    # channels per grid cell (C) after the pointwise convolution; > 0
    channels: 32
    # kernel of the depthwise convolution along time; > 0
    kernel_time: 3
    # kernel of the depthwise convolution along features; > 0
    kernel_feature: 3
    # attention heads; must divide channels; > 0
    heads: 4
    # self-attention blocks; > 0
    attention_layers: 1
    # attention tokens: grid (every time x feature cell) or time (one per step); one of: grid, time
    tokens: grid
    # positional information: learned embedding or none; one of: learned, none
    positional: learned
    # pooling over tokens to one vector; one of: mean, max
    pooling: mean
    # size of the history feature (Linear + LayerNorm after pooling); > 0
    feature_dim: 64
    # critics encode past actions (false: CAE-TD3-FO); variant 0 only
    action_history: true
    # 0: main design; 1: one joint obs-action encoder in each network; 2: actor emits N+1 actions, no action encoder; 3: as 2 with the actor emitting a_t only, critic without action history; in [0, 3]
    variant: 0
  # LSTM-TD3 networks (lstm_td3)
  lstm:
    # Linear+ReLU layers before the LSTM; each > 0
    pre_lstm: [128]
    # LSTM hidden size; > 0
    lstm_hidden: 128
    # LSTM layers; > 0
    lstm_layers: 1
    # Linear+ReLU layers after the LSTM; each > 0
    after_lstm: []
    # Linear+ReLU layers on the current observation (and action); each > 0
    current: [128, 128]
    # Linear+ReLU layers after combining memory and current feature; each > 0
    post: [128]
    # the actor's history holds (o, a) pairs
    actor_past_actions: true
    # the critics' history holds (o, a) pairs (reference code: false; see docs/algorithms/lstm_td3.md)
    critic_past_actions: false
  # recurrent model-free TD3 networks (rmf)
  rmf:
    # recurrent cell; one of: gru, lstm
    rnn: gru
    # RNN hidden size; > 0
    hidden: 128
    # observation embedding size; > 0
    obs_embed: 32
    # previous-action embedding size (0: not an input); >= 0
    action_embed: 16
    # previous-reward embedding size (0: not an input); >= 0
    reward_embed: 16
    # actor's current-observation shortcut size; > 0
    shortcut: 32
    # hidden sizes of the policy and Q heads; each > 0
    heads: [256, 256]
    # length of the sampled training subsequences; in [1, 100000]
    seq_len: 64
    # actor loss -min(Q1, Q2) (pomdp-baselines) instead of -Q1
    actor_loss_min_q: true

# replay buffer
buffer:
  # replay capacity in environment steps; in [1, 1000000000000]
  capacity: 1000000
  # episode-start windows: zero_pad (zeros + mask) or random_prefix (first N steps random); one of: zero_pad, random_prefix
  episode_start: random_prefix

# training loop
train:
  # environment steps of training; > 0
  total_steps: 1000000
  # uniform-random steps before the policy acts (auto: 1000 for the pendulums, else 25000; rmf: 10 episodes at the time limit, 2000 on Pendulum-v1, else 10000); >= 0
  start_steps: 25000
  # minibatch size of each update; in [1, 1000000]
  batch_size: 256
  # torch intra-op threads (1 is fastest on small CPUs); in [1, 1024]
  threads: 1
  # 1, or 2: the twin critics run concurrently on two threads (td3, fw_td3, cae_td3, cae_td3_fo; the same results bit for bit; the run then uses 2 x threads cores); in [1, 2]
  critic_threads: 1
  # environment steps between checkpoints; > 0
  checkpoint_every: 25000
  # environment steps between progress lines; > 0
  log_every: 1000

# evaluation
eval:
  # environment steps between deterministic evaluations; > 0
  every: 5000
  # episodes per evaluation; in [1, 1000000]
  episodes: 10
