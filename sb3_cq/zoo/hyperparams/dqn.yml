# DQN baseline (stable_baselines3.DQN), rl-zoo format, keyed by env id:
#   python -m sb3_cq.zoo train --algo dqn --env WallFollowingDiscrete-v1 [--seed 0] [-tb runs/]
#
# Starting point: rl_zoo3's tuned DQN for LunarLander-v3 (rl_zoo3/hyperparams/dqn.yml), the zoo's
# closest task (a low-dimensional vector observation, a handful of discrete actions), with the budget and
# discount of the paper's experiments so that the comparison with CAQ is at equal settings. Not tuned on
# WallFollowing: the benchmark reports what these settings give.

WallFollowingDiscrete-v1: &dqn-room
  n_timesteps: 10000             # the paper's learning budget (section 4), as for caq.yml
  policy: MlpPolicy              # SB3: a 16-dim vector observation
  learning_rate: !!float 6.3e-4  # rl_zoo3 dqn.yml LunarLander-v3
  batch_size: 128                # rl_zoo3 dqn.yml LunarLander-v3
  buffer_size: 50000             # rl_zoo3 dqn.yml LunarLander-v3 (holds the whole 10,000-step run)
  learning_starts: 500           # two episodes of 250 steps before the first update (budget is only 10k)
  gamma: 0.95                    # γ of the paper's Table 1: the same discounted objective as CAQ
  target_update_interval: 250    # rl_zoo3 dqn.yml LunarLander-v3 (= one episode here)
  train_freq: 4                  # rl_zoo3 dqn.yml LunarLander-v3
  gradient_steps: 1              # one gradient step per 4 env steps (zoo: -1, i.e. as many as steps: 4x the cost)
  exploration_fraction: 0.12     # rl_zoo3 dqn.yml LunarLander-v3
  exploration_final_eps: 0.1     # rl_zoo3 dqn.yml LunarLander-v3
  # 16 inputs and 5 actions: two layers of 64 (SB3's default for DQN) are ample; the zoo's 256x256
  # for LunarLander would cost 10x the compute for a 16-dim input on our 2 CPU cores.
  policy_kwargs: "dict(net_arch=[64, 64])"
  # The env's per-episode totals reach Monitor, monitor.csv and TensorBoard. Monitor wants a tuple,
  # which YAML cannot write: the zoo evaluates this string (as it does policy_kwargs).
  monitor_kwargs: "dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))"
  callback:                      # per-episode metrics, hyperparameters and pictures in TensorBoard (-tb)
    - sb3_cq.tools.callbacks.EpisodeMetricsCallback:
        verbose: 0                # no warning when run without -tb
    - sb3_cq.tools.callbacks.TrajectoryImageCallback:
        picture_freq: 10          # episodes between two pictures (and after the first)
        verbose: 0

# Figure 8 furnished room: the paper's from-scratch budget there (section 4: about 25,000 steps).
WallFollowingFurnishedDiscrete-v1:
  <<: *dqn-room
  n_timesteps: 25000         # section 4: ~25,000 steps to learn this room from scratch
