# ContinuousActionQ on Pendulum-v1 in the residual form with a decision interval and the reward in the
# paper's units (`-conf residual_scaled`): caq_residual_repeat.yml's entry (sb3_cq.wrappers.residual's wrapper, the
# shipped PendulumReflex acting at every step, CAQ learning corrections of it held for 4 environment steps
# by sb3_cq.wrappers.action_repeat.ActionRepeat), with sb3_cq.wrappers.reward_scale.AffineReward between them, so that the
# learner's reward is scale * (z + offset) (the env's own returns are what every evaluation reports).
# Why (sb3_cq.wrappers.reward_scale's docstring): section 2.1's bias (k_q for the reflex's action, [0, k_q/2] for
# the others) and section 3.2's blend (weights 1 / (2 + ΔQ²)) are written in the paper's reward units,
# 0.1 in the lane / -3.0 outside it, a reflex earning about 0 per step; Pendulum's reward is <= 0
# everywhere, with returns in the hundreds. The two constants were set from the task's reward definition
# and the reflex's own score before any learner ran on this form (not tuned):
#   offset 1.313: minus the reflex's mean reward per step (-262.6 in 200 steps over seeds 1000..1099,
#                 benchmarks/results/gym_reflexes.md), so the reflex earns about 0 per step, as the paper's;
#   scale 0.047623: the paper's reward width 3.1 over one decision's reward width, 4 steps of
#                 pi^2 + 0.1 * 8^2 + 0.001 * 2^2 = 16.2736 (65.0945).
# Everything else is Table 1's (k_q 3.0, γ 0.95 per decision, λ 0.7, α 0.1), k_r in shares of each
# observation dimension's range; the budget is caq_residual_repeat.yml's, 50,000 decisions.
#   python -m sb3_cq.zoo train --algo caq --env Pendulum-v1 -conf residual_scaled
Pendulum-v1:
  n_timesteps: 50000          # decisions (x 4 environment steps)
  policy: ITPMPolicy          # the map of section 2
  action_mode: continuous     # section 3.2
  reward_mode: discounted     # section 3.2
  observation_scale: bounds   # cos θ, sin θ in [-1, 1], θ̇ in [-8, 8]
  receptive_field: 0.1        # k_r in shares of each dimension's range
  env_wrapper:
    - sb3_cq.wrappers.residual.ResidualReflexWrapper:
        scale: 0.5
    - sb3_cq.wrappers.reward_scale.AffineReward:
        offset: 1.313
        scale: 0.047623
    - sb3_cq.wrappers.action_repeat.ActionRepeat:
        repeat: 4
