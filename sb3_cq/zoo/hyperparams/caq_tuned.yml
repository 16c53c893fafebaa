# ContinuousActionQ's `tuned` settings (rl-zoo format), written by `python -m benchmarks.tune_caq`:
# trial caq-room-v1-f#45 of RL Zoo's optimizer, chosen on held-out seeds in both rooms
# (benchmarks/results/tuning/report.md). Everything not named here is Table 1's.
#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -conf tuned

WallFollowing-v1: &caq-tuned
  n_timesteps: 10000
  policy: ITPMPolicy
  action_mode: continuous
  reward_mode: discounted
  gamma: 0.978792
  initial_q: 3.065693
  learning_rate: 0.341446
  nearest_lr: 0.007812
  neighbor_lr: 0.000308
  other_q_fraction: 0.192452
  receptive_field: 0.248197
  trace_decay: 0.798033
  monitor_kwargs: "dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))"
  callback:
    - sb3_cq.callbacks.EpisodeMetricsCallback:
        verbose: 0
    - sb3_cq.callbacks.TrajectoryImageCallback:
        picture_freq: 10
        verbose: 0

WallFollowingDiscrete-v1:
  <<: *caq-tuned
  action_mode: discrete

WallFollowingFurnished-v1:
  <<: *caq-tuned

WallFollowingFurnishedDiscrete-v1:
  <<: *caq-tuned
  action_mode: discrete
