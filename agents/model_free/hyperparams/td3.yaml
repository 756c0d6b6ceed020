# TD3 hyperparameters (rl-zoo3 style): one entry per env id, over the `default` entry.
# Keys are the fields of agents.model_free.hyperparams.TD3Hyperparams; an unknown key is an
# error. An env entry replaces only the keys it names.
default:
  n_envs: 1
  learning_rate: 1.0e-3
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  action_noise_sigma: 0.1   # Gaussian exploration noise, in the [-1, 1] action units
  net_arch: [400, 300]
  normalize_reward: false

CLUE-5Zone-Pittsburgh-v0: {}
CLUE-5Zone-Tucson-v0: {}
CLUE-5Zone-NewYork-v0: {}
