# SAC baseline (stable_baselines3.SAC), rl-zoo format, keyed by env id:
#   python -m sb3_cq.zoo train --algo sac --env WallFollowing-v1 [--seed 0] [-tb runs/]
#
# Starting point: rl_zoo3's tuned SAC for Pendulum-v1 (rl_zoo3/hyperparams/sac.yml: SB3 defaults with
# learning_rate 1e-3), the zoo's closest task (a low-dimensional vector observation, one action in
# [-1, 1]), with the budget and discount of the paper's experiments. Not tuned on WallFollowing.
#
# Kept affordable on 2 CPU cores: SAC does a gradient step of an actor and two critics per env step.
# SB3's default 256x256 networks and 256-sample batches cost about 10x more per step than 64x64 with
# batches of 128, and a 16-dimensional input with a 1-dimensional action does not need them.

WallFollowing-v1: &sac-room
  n_timesteps: 10000            # the paper's learning budget (section 4), as for caq.yml
  policy: MlpPolicy          # SB3: a 16-dim vector observation
  learning_rate: !!float 1e-3   # rl_zoo3 sac.yml Pendulum-v1
  buffer_size: 50000            # holds the whole 10,000-step run (SB3 default: 1e6)
  learning_starts: 500          # two episodes of 250 steps before the first update (SB3 default: 100)
  batch_size: 128               # half of SB3's 256: see the cost note above
  gamma: 0.95                   # γ of the paper's Table 1: the same discounted objective as CAQ
  tau: 0.005                    # SB3 default
  train_freq: 1                 # SB3 default: one gradient step per env step
  gradient_steps: 1             # SB3 default
  ent_coef: auto                # SB3 default: entropy coefficient learned
  policy_kwargs: "dict(net_arch=[64, 64])"  # small MLP for a 16-dim input: see the cost note above
  # The env's per-episode totals reach Monitor, monitor.csv and TensorBoard. Monitor wants a tuple,
  # which YAML cannot write: the zoo evaluates this string (as it does policy_kwargs).
  monitor_kwargs: "dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))"
  callback:                     # per-episode metrics, hyperparameters and pictures in TensorBoard (-tb)
    - sb3_cq.tools.callbacks.EpisodeMetricsCallback:
        verbose: 0                # no warning when run without -tb
    - sb3_cq.tools.callbacks.TrajectoryImageCallback:
        picture_freq: 10          # episodes between two pictures (and after the first)
        verbose: 0

# Figure 8 furnished room: the paper's from-scratch budget there (section 4: about 25,000 steps).
WallFollowingFurnished-v1:
  <<: *sac-room
  n_timesteps: 25000         # section 4: ~25,000 steps to learn this room from scratch
