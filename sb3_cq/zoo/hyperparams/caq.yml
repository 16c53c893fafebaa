# ContinuousActionQ (sb3_cq), rl-zoo format: top-level keys are env ids, read by rl_zoo3 itself.
#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 [--seed 0] [-tb runs/]
#
# Values: Table 1 of Millán, Posenato & Dedieu (2002), "Parameter values used in the experiments",
# section 4; they are also ContinuousActionQ's constructor defaults and are repeated here so that the
# saved config.yml of every run states them.
#
# The paper's four learners are selected with two settings (defaults: continuous, discounted):
#   action_mode: continuous | discrete     (section 3.2 vs 3.1)
#   reward_mode: discounted | average      (Sarsa(λ) vs R-learning, section 3.3)
# e.g. discrete-action average-reward Q-learning:
#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -params "action_mode:'discrete'" "reward_mode:'average'"
# (-params values are evaluated as Python by the zoo, hence the inner quotes).

WallFollowing-v1: &caq-room
  # Section 4: the learning curves (figures 3-7) and the trajectories of figure 6 span 10,000 steps.
  n_timesteps: 10000
  policy: ITPMPolicy          # the map of section 2 (sb3_cq.ITPMPolicy), the only CAQ policy
  action_mode: continuous     # section 3.2, the paper's proposed method
  reward_mode: discounted     # section 3.2 (discounted), the best of the four in figure 7
  receptive_field: 0.2        # k_r, width of receptive field (Table 1)
  initial_q: 3.0              # k_q, initial Q-value of the reflex action (Table 1)
  nearest_lr: 0.05            # δ, ITPM learning rate of the nearest unit (Table 1)
  neighbor_lr: 0.005          # δ_r, ITPM learning rate of its neighbours (Table 1)
  exploration_rate: 0.0       # ε, exploration rate of the discrete methods (Table 1)
  trace_decay: 0.7            # λ, trace-decay factor (Table 1)
  gamma: 0.95                 # γ, discount factor (Table 1)
  learning_rate: 0.1          # α, TD learning rate (Table 1); the zoo turns it into a constant schedule
  average_reward_lr: 0.1      # β0, initial average-reward rate (Table 1), used by reward_mode: average
  n_actions: 5                # M = 5: -30, -15, 0, +15, +30 degrees (Table 1), evenly spaced over the Box
  # The per-episode totals the env puts in info (envs/wallfollow, docs/architecture.md) reach Monitor,
  # monitor.csv, rollout/ep_*_mean and TensorBoard.
  # Monitor wants a tuple, which YAML cannot write: the zoo evaluates this string (as it does policy_kwargs).
  monitor_kwargs: "dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))"
  # TensorBoard (with -tb): per-episode metrics and the hyperparameters, and every 10 episodes the last
  # trajectory in the arena and the map's units where they are active (like the paper's figure 1).
  callback:
    - sb3_cq.tools.callbacks.EpisodeMetricsCallback:
        verbose: 0                # no warning when run without -tb
    - sb3_cq.tools.callbacks.TrajectoryImageCallback:
        picture_freq: 10          # episodes between two pictures (and after the first)
        verbose: 0

# The paper's discrete-action methods on the env with the 5 discrete actions themselves (section 3.1).
WallFollowingDiscrete-v1:
  <<: *caq-room
  action_mode: discrete       # a Discrete(5) action space has no continuum to blend over

# Figure 8 room with shelves and tables: section 4 reports about 25,000 learning steps from scratch.
WallFollowingFurnished-v1:
  <<: *caq-room
  n_timesteps: 25000         # section 4: ~25,000 steps to learn this room from scratch

WallFollowingFurnishedDiscrete-v1:
  <<: *caq-room
  n_timesteps: 25000         # section 4: ~25,000 steps to learn this room from scratch
  action_mode: discrete       # section 3.1: the Discrete(5) actions themselves

# Standard Gymnasium tasks, each started from the crude reflex sb3_cq ships for it (sb3_cq/reflexes/gym_tasks.py;
# ContinuousActionQ takes it by itself for these ids). Table 1 for everything the paper fixes; the
# receptive field is measured in shares of each observation dimension's range (observation_scale),
# because Table 1's raw k_r = 0.2 means nothing on these spaces (on MountainCar it spans every velocity).
# Budgets: each line names RL Zoo's own for SAC or DQN on the id (rl_zoo3/hyperparams).
Pendulum-v1:
  n_timesteps: 20000          # RL Zoo's SAC: 20,000
  policy: ITPMPolicy          # the map of section 2
  action_mode: continuous     # section 3.2
  reward_mode: discounted     # section 3.2
  observation_scale: bounds   # cos θ, sin θ in [-1, 1], θ̇ in [-8, 8]
  receptive_field: 0.1        # k_r in shares of each dimension's range

MountainCarContinuous-v0:
  n_timesteps: 20000          # 2/5 of RL Zoo's SAC (50,000): the budget its zoo study and held-out check ran at
  policy: ITPMPolicy          # the map of section 2
  action_mode: continuous     # section 3.2
  reward_mode: discounted     # section 3.2
  observation_scale: bounds   # position in [-1.2, 0.6], velocity in [-0.07, 0.07]
  receptive_field: 0.05       # k_r: the velocity range is narrow, so finer

CartPole-v1:
  n_timesteps: 50000          # RL Zoo's DQN: 50,000
  policy: ITPMPolicy          # the map of section 2
  action_mode: discrete       # Discrete(2): no continuum to blend over
  reward_mode: discounted     # section 3.1
  n_actions: 2                # M: the env's two actions
  observation_scale: [4.8, 3.0, 0.42, 3.0]   # x [m], ẋ, θ [rad], θ̇: the velocities are unbounded
  receptive_field: 0.1        # k_r in shares of each scale

# Two commands (main and lateral engine, Box(2,)): the paper has one continuous command, so CAQ learns
# here in its discrete mode over a product grid of 5 values per command (sb3_cq.wrappers.action_grid, our
# extension: 25 discrete actions, no continuous blend across the two dimensions). The wrapper's own
# reflex is the shipped LunarLanderReflex's action as its grid index (every action of that reflex lies on
# the grid). The env's declared observation bounds (±2.5 m, ±10 velocity units, ±2π) are far wider than
# what a flight visits, so k_r is measured in shares of a scale per dimension instead (as for CartPole-v1):
# the span of the observations the reflex visits (1st to 99th percentile over 10 episodes, rounded),
# and 1 for the two leg contacts (0 or 1), so a contact always lies outside the receptive field.
LunarLanderContinuous-v3:
  n_timesteps: 500000         # RL Zoo's SAC: 500,000
  policy: ITPMPolicy          # the map of section 2
  action_mode: discrete       # section 3.1: the grid's discrete actions (no blend across dimensions)
  reward_mode: discounted     # section 3.1
  n_actions: 25               # M = 5 values per command, 5 × 5 grid points
  observation_scale: [1.0, 1.5, 1.0, 0.3, 0.5, 0.5, 1.0, 1.0]   # x, y, ẋ, ẏ, θ [rad], θ̇, left leg, right leg
  receptive_field: 0.1        # k_r in shares of each scale
  env_wrapper:
    - sb3_cq.wrappers.action_grid.GridActionWrapper:
        n_per_dim: 5
