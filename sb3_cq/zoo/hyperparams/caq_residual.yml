# ContinuousActionQ on the residual form of a Gymnasium task (`-conf residual`): the map learns
# corrections of the shipped crude reflex instead of copying it unit by unit (sb3_cq.wrappers.residual,
# docs/gym-tasks.md). The env is wrapped in sb3_cq.wrappers.residual.ResidualReflexWrapper (the reflex is the
# one sb3_cq.reflexes.gym_tasks ships for the id; scale 0.5, the wrapper's default: a correction reaches half the
# action range), whose own reflex is the zero correction, so every new unit favours "do what the
# reflex does" and the learner starts exactly from the reflex. Everything else is caq.yml's entry
# (Table 1, k_r in shares of each observation dimension's range); the budget is RL Zoo's SAC budget.
#   python -m sb3_cq.zoo train --algo caq --env Pendulum-v1 -conf residual
Pendulum-v1:
  n_timesteps: 20000          # RL Zoo's SAC: 20,000
  policy: ITPMPolicy          # the map of section 2
  action_mode: continuous     # section 3.2
  reward_mode: discounted     # section 3.2
  observation_scale: bounds   # cos θ, sin θ in [-1, 1], θ̇ in [-8, 8]
  receptive_field: 0.1        # k_r in shares of each dimension's range
  env_wrapper:
    - sb3_cq.wrappers.residual.ResidualReflexWrapper:
        scale: 0.5

MountainCarContinuous-v0:
  n_timesteps: 50000          # RL Zoo's SAC: 50,000
  policy: ITPMPolicy          # the map of section 2
  action_mode: continuous     # section 3.2
  reward_mode: discounted     # section 3.2
  observation_scale: bounds   # position in [-1.2, 0.6], velocity in [-0.07, 0.07]
  receptive_field: 0.05       # k_r: the velocity range is narrow, so finer
  env_wrapper:
    - sb3_cq.wrappers.residual.ResidualReflexWrapper:
        scale: 0.5
