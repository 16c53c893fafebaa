# --- wallfollow (benchmarks.scripts.tune_caq) ---
# ContinuousActionQ's `tuned` settings (rl-zoo format). WallFollowing-v1 and
# WallFollowingFurnished-v1: search #70 of the learner search (issue 20; `python -m
# benchmarks.scripts.learner_search --round 22`), shipped by learner_options round 34 with
# learner_options round 34's setting "search #70, κ=0" (blend_scale 0.0) on top
# (benchmarks/results/learner/summary.md), written by `python -m benchmarks.scripts.ship_search`.
# The discrete entries: the same trial in discrete mode, shipped by learner_options round 32
# (confirmed in the discrete rooms on held-out seeds). Everything not named here is Table 1's.
#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -conf tuned

WallFollowing-v1: &caq-tuned
  n_timesteps: 10000
  policy: ITPMPolicy
  action_mode: continuous
  reward_mode: discounted
  blend_scale: 0.0
  gamma: 0.990555795895276
  initial_q: 4.301735790573616
  learning_rate: 0.3936169478823685
  nearest_lr: 0.0005191087388873813
  neighbor_lr: 1.2047756508207469e-05
  neighbor_smoothing: 0.25
  other_q_fraction: 0.044386079495265074
  receptive_field: 0.46733132286080875
  reflex_action_lead: 0.9948897337942525
  reflex_as_action: true
  reflex_yields_at_failures: true
  trace_decay: 0.8377772005349851
  monitor_kwargs: "dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))"
  callback:
    - sb3_cq.tools.callbacks.EpisodeMetricsCallback:
        verbose: 0
    - sb3_cq.tools.callbacks.TrajectoryImageCallback:
        picture_freq: 10
        verbose: 0

WallFollowingFurnished-v1:
  <<: *caq-tuned

WallFollowingDiscrete-v1: &caq-tuned-discrete
  n_timesteps: 10000
  policy: ITPMPolicy
  action_mode: discrete
  reward_mode: discounted
  gamma: 0.990555795895276
  initial_q: 4.301735790573616
  learning_rate: 0.3936169478823685
  nearest_lr: 0.0005191087388873813
  neighbor_lr: 1.2047756508207469e-05
  neighbor_smoothing: 0.25
  other_q_fraction: 0.044386079495265074
  receptive_field: 0.46733132286080875
  reflex_action_lead: 0.9948897337942525
  reflex_as_action: true
  reflex_yields_at_failures: true
  trace_decay: 0.8377772005349851
  monitor_kwargs: "dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))"
  callback:
    - sb3_cq.tools.callbacks.EpisodeMetricsCallback:
        verbose: 0
    - sb3_cq.tools.callbacks.TrajectoryImageCallback:
        picture_freq: 10
        verbose: 0

WallFollowingFurnishedDiscrete-v1:
  <<: *caq-tuned-discrete

# --- Gymnasium tasks (benchmarks.scripts.tune_gym) ---
# CAQ's tuned settings on Gymnasium tasks, written by `python -m benchmarks.scripts.tune_gym`
# (each entry names the report of its choice); the rest of each entry is its form's shipped entry
# (caq.yml, or caq_<form>.yml for the residual forms).

# residual form, candidate #28 (benchmarks/results/tuning/gym_tasks.md)
# + κ=0 shipped by learner_gym round 35 (gym-confirm-mountaincar-35.md: confirmed)
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: ITPMPolicy
  action_mode: continuous
  reward_mode: discounted
  observation_scale: bounds
  receptive_field: 0.158388
  env_wrapper:
  - sb3_cq.wrappers.residual.ResidualReflexWrapper:
      scale: 0.5
  initial_q: 4.999954
  nearest_lr: 0.000349
  trace_decay: 0.81503
  learning_rate: 0.03663
  other_q_fraction: 0.20416
  gamma: 0.807152
  neighbor_lr: 3.3e-05
  blend_scale: 0.0

# paper form, candidate #53: level with the reflex on the held-out seeds, the mean above it (191.32 vs 190.76, Welch p 0.94) (benchmarks/results/tuning/gym_tasks-lunarlander.md)
LunarLanderContinuous-v3:
  n_timesteps: 50000
  policy: ITPMPolicy
  action_mode: discrete
  reward_mode: discounted
  n_actions: 25
  observation_scale:
  - 1.0
  - 1.5
  - 1.0
  - 0.3
  - 0.5
  - 0.5
  - 1.0
  - 1.0
  receptive_field: 0.150036
  env_wrapper:
  - sb3_cq.wrappers.action_grid.GridActionWrapper:
      n_per_dim: 5
  initial_q: 5.395318
  nearest_lr: 0.000127
  trace_decay: 0.88222
  learning_rate: 0.022988
  other_q_fraction: 0.109299
  gamma: 0.989113
  neighbor_lr: 2.4e-05

# paper form, candidate #6: the best found, below the reflex on the held-out seeds (348.83 vs 398.03, Welch p 0.34) (benchmarks/results/tuning/gym_tasks-cartpole-screened.md)
# + R lead μ=0.5 k_q, yields at falls shipped by learner_gym round 36 (gym-confirm-cartpole-36.md: confirmed)
CartPole-v1:
  n_timesteps: 50000
  policy: ITPMPolicy
  action_mode: discrete
  reward_mode: discounted
  n_actions: 2
  observation_scale:
  - 4.8
  - 3.0
  - 0.42
  - 3.0
  receptive_field: 0.165415
  initial_q: 3.612939
  nearest_lr: 0.00286
  trace_decay: 0.209272
  learning_rate: 0.035284
  other_q_fraction: 0.263749
  gamma: 0.991822
  neighbor_lr: 4.9e-05
  env_wrapper:
  - sb3_cq.wrappers.failures.TerminationFailure
  reflex_action_lead: 1.8064695
  reflex_as_action: true
  reflex_yields_at_failures: true

# residual_scaled form, candidate #89: beats the reflex on the held-out seeds (-195.55 vs -234.80, Welch p 0.031) (benchmarks/results/tuning/gym_tasks-pendulum-screened.md)
Pendulum-v1:
  n_timesteps: 50000
  policy: ITPMPolicy
  action_mode: continuous
  reward_mode: discounted
  observation_scale: bounds
  receptive_field: 0.170022
  env_wrapper:
  - sb3_cq.wrappers.residual.ResidualReflexWrapper:
      scale: 0.5
  - sb3_cq.wrappers.reward_scale.AffineReward:
      offset: 1.313
      scale: 0.047623
  - sb3_cq.wrappers.action_repeat.ActionRepeat:
      repeat: 4
  initial_q: 1.33012
  nearest_lr: 0.119045
  trace_decay: 0.801323
  learning_rate: 0.019144
  other_q_fraction: 0.05001
  gamma: 0.994998
  neighbor_lr: 0.002531

# --- how each entry compares (benchmarks.scripts.tuned_comments) ---
# Written by `python -m benchmarks.scripts.tuned_comments` from the suites' committed results (nothing
# re-run): each entry above against its reflex alone and residual SAC on the same task.
# WallFollowing-v1 (baselines suite, 10,000 steps, IQM evaluation reward per episode): this entry 16.20 (15
# runs), the reflex alone -6.72 (5), residual SAC 14.26 (5): above its reflex, above residual SAC
# (benchmarks/results/baselines/report.md).
# WallFollowingFurnished-v1: the same settings; the baselines suite runs the room alone, so it is not
# compared with residual SAC there (benchmarks/results/learner/summary.md compares it with the entry before
# it and with its reflex on held-out seeds).
# WallFollowingDiscrete-v1, WallFollowingFurnishedDiscrete-v1: search #70 in discrete mode since
# learner_options round 32; the baselines suite runs CAQ in continuous mode only, so they are not compared
# with residual SAC (benchmarks/results/learner/summary.md compares them with the entry before them and with
# their reflex on held-out seeds).
# Pendulum-v1 (gym-tasks suite, IQM evaluation return): this entry -243.80 at 20,000 steps and -201.62 at
# 200,000 steps; the reflex alone -241.83 at 20,000 steps and -241.83 at 200,000 steps; residual SAC -246.18
# at 2,000 steps and -140.67 at 20,000 steps: at the full budget above its reflex, below residual SAC
# (benchmarks/results/gym-tasks/report.md).
# MountainCarContinuous-v0 (gym-tasks suite, IQM evaluation return): this entry 91.85 at 5,000 steps and
# 94.78 at 50,000 steps; the reflex alone 89.34 at 5,000 steps and 89.34 at 50,000 steps; residual SAC 92.03
# at 5,024 steps and 90.42 at 50,016 steps: at the full budget above its reflex, above residual SAC
# (benchmarks/results/gym-tasks/report.md).
# LunarLanderContinuous-v3 (gym-tasks suite, IQM evaluation return): this entry 185.63 at 5,000 steps and
# 188.11 at 50,000 steps; the reflex alone 193.01 at 5,000 steps and 193.01 at 50,000 steps; residual SAC
# 203.05 at 50,000 steps: at the full budget not above its reflex, residual SAC not run there
# (benchmarks/results/gym-tasks/report.md).
# CartPole-v1 (gym-tasks suite, IQM evaluation return): this entry 410.26 at 5,000 steps and 409.61 at
# 50,000 steps; the reflex alone 403.44 at 5,000 steps and 403.44 at 50,000 steps; residual SAC not run: at
# the full budget above its reflex, residual SAC not run there (benchmarks/results/gym-tasks/report.md).
