# MaskablePPO (sb3-contrib) on DiscreteContactAction: moves x a placement grid, masked.
# The RL Zoo's format, keyed by task id (mc-gym train reads it; the zoo itself has no
# MaskablePPO). `where` on a 7 x 7 grid of the reach window (0.27 m apart), yaw kept.
default: &default
  env_wrapper:
    - mc_gym.envs.wrappers.DiscreteContactAction:
        grid: [7, 7, 1]
  env_kwargs:
    low_level: statics
  n_envs: 2
  n_timesteps: !!float 2e4
  policy: MultiInputPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[128, 128], vf=[128, 128]))"
  n_steps: 256
  batch_size: 128
  n_epochs: 5
  learning_rate: !!float 1e-4
  gamma: 0.99
  ent_coef: 0.0
  clip_range: 0.1

mc_gym/Walk-v0: *default
mc_gym/Stairs-v0: *default
mc_gym/SteppingStones-v0: *default
mc_gym/TiltedSpiral-v0: *default
mc_gym/Ladder-v0: *default
mc_gym/WallStandup-v0: *default
mc_gym/Crawl-v0: *default
mc_gym/CarIngress-v0: *default
mc_gym/CargoBay-v0: *default
