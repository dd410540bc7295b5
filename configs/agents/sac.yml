# SAC (stable-baselines3) on FlatContactAction, for the tasks where an off-policy
# learner fits (short episodes, costly steps). The RL Zoo's format, keyed by task id.
default: &default
  env_wrapper:
    - mc_gym.envs.wrappers.FlatContactAction
  env_kwargs:
    low_level: statics
  n_envs: 1
  n_timesteps: !!float 2e4
  policy: MultiInputPolicy
  policy_kwargs: "dict(net_arch=[256, 256])"
  learning_starts: 500
  buffer_size: 50000
  batch_size: 256
  learning_rate: !!float 3e-4
  gamma: 0.99
  train_freq: 4

mc_gym/Walk-v0: *default
mc_gym/Stairs-v0: *default
mc_gym/SteppingStones-v0: *default
mc_gym/TiltedSpiral-v0: *default
