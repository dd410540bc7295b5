# rsl_rl's PPO runner (OnPolicyRunner) on RslRlVecEnv (flat actions, flattened
# observations), keyed by task id; `mc-gym train --algo rsl_rl_ppo` reads it.
default: &default
  num_envs: 2
  env_kwargs:
    low_level: statics
  n_timesteps: !!float 2e4
  runner:
    num_steps_per_env: 64
    save_interval: 10
    obs_groups: {actor: [policy], critic: [critic]}
    algorithm: {class_name: PPO, learning_rate: !!float 1e-4, num_learning_epochs: 5, num_mini_batches: 4}
    actor:
      class_name: MLPModel
      hidden_dims: [256, 256]
      distribution_cfg: {class_name: GaussianDistribution}
    critic: {class_name: MLPModel, hidden_dims: [256, 256]}

mc_gym/Walk-v0: *default
mc_gym/Stairs-v0: *default
mc_gym/SteppingStones-v0: *default
mc_gym/TiltedSpiral-v0: *default
