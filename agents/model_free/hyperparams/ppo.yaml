# PPO hyperparameters (rl-zoo3 style): one entry per env id, over the `default` entry.
# Keys are the fields of agents.model_free.hyperparams.PPOHyperparams; an unknown key is an
# error. An env entry replaces only the keys it names.
default:
  n_envs: 4                 # 4 buildings in one process (DummyVecEnv): rollouts of 4 x n_steps
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99               # 15-minute steps: an effective horizon of ~25 h
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  log_std_init: 0.0         # SB3 default: std 1 in [-1, 1] units = ±7.5 °C; try -1 (±2.8 °C)
  net_arch: [64, 64]
  normalize_reward: true

CLUE-5Zone-Pittsburgh-v0: {}
CLUE-5Zone-Tucson-v0: {}
CLUE-5Zone-NewYork-v0: {}
