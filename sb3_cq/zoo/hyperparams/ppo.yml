# PPO baseline (stable_baselines3.PPO), rl-zoo format, keyed by env id:
#   python -m sb3_cq.zoo train --algo ppo --env WallFollowing-v1 [--seed 0] [-tb runs/]
#
# Starting point: rl_zoo3's tuned PPO for Pendulum-v1 (rl_zoo3/hyperparams/ppo.yml), the zoo's closest
# task (a low-dimensional vector observation, one continuous action in [-1, 1]), with the budget and
# discount of the paper's experiments. Not tuned on WallFollowing: the benchmark reports what it gives.

WallFollowing-v1: &ppo-room
  n_timesteps: 10000         # the paper's learning budget (section 4), as for caq.yml
  policy: MlpPolicy          # SB3: a 16-dim vector observation
  n_envs: 4                  # rl_zoo3 ppo.yml Pendulum-v1
  n_steps: 256               # 4 x 256 = 1,024 steps per update: ~10 updates in the 10k budget (zoo: 1024)
  batch_size: 64             # SB3 default
  gae_lambda: 0.95           # rl_zoo3 ppo.yml Pendulum-v1
  gamma: 0.95                # γ of the paper's Table 1: the same discounted objective as CAQ
  n_epochs: 10               # rl_zoo3 ppo.yml Pendulum-v1
  ent_coef: 0.0              # rl_zoo3 ppo.yml Pendulum-v1
  learning_rate: !!float 1e-3  # rl_zoo3 ppo.yml Pendulum-v1
  clip_range: 0.2            # rl_zoo3 ppo.yml Pendulum-v1
  use_sde: True              # rl_zoo3 ppo.yml Pendulum-v1 (smooth exploration for a steering command)
  sde_sample_freq: 4         # rl_zoo3 ppo.yml Pendulum-v1
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]))"  # SB3's default size, ample for 16 inputs
  # The env's per-episode totals reach Monitor, monitor.csv and TensorBoard. Monitor wants a tuple,
  # which YAML cannot write: the zoo evaluates this string (as it does policy_kwargs).
  monitor_kwargs: "dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))"
  callback:                  # per-episode metrics, hyperparameters and pictures in TensorBoard (-tb)
    - sb3_cq.tools.callbacks.EpisodeMetricsCallback:
        verbose: 0                # no warning when run without -tb
    - sb3_cq.tools.callbacks.TrajectoryImageCallback:
        picture_freq: 10          # episodes between two pictures (and after the first)
        verbose: 0

# Figure 8 furnished room: the paper's from-scratch budget there (section 4: about 25,000 steps).
WallFollowingFurnished-v1:
  <<: *ppo-room
  n_timesteps: 25000         # section 4: ~25,000 steps to learn this room from scratch
