# PPO (stable-baselines3) on FlatContactAction: a score per move (masked argmax) and
# `where`. The RL Zoo's format, keyed by task id; the zoo runs it as it is:
#   python -m rl_zoo3.train --algo ppo --env mc_gym/Walk-v0 --gym-packages mc_gym \
#     -conf configs/agents/ppo.yml
default: &default
  env_wrapper:
    - mc_gym.envs.wrappers.FlatContactAction
  env_kwargs:
    low_level: statics
  n_envs: 2
  n_timesteps: !!float 2e4
  policy: MultiInputPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[256, 256], vf=[256, 256]), log_std_init=-1.0)"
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
