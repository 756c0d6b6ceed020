# SAC hyperparameters (rl-zoo3 style): one entry per env id, over the `default` entry.
# Keys are the fields of agents.model_free.hyperparams.SACHyperparams; an unknown key is an
# error. An env entry replaces only the keys it names.
default:
  n_envs: 1
  learning_rate: 3.0e-4
  buffer_size: 200000       # the whole of a 200k-step run (1.6e8 B of float32 observations)
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  net_arch: [256, 256]
  normalize_reward: false

CLUE-5Zone-Pittsburgh-v0: {}
CLUE-5Zone-Tucson-v0: {}
CLUE-5Zone-NewYork-v0: {}
