# ContinuousActionQ on the residual form of Pendulum-v1 with a decision interval (`-conf residual_repeat`):
# the env is wrapped in sb3_cq.wrappers.residual.ResidualReflexWrapper (the shipped PendulumReflex acts at every
# step; CAQ learns corrections of it, scale 0.5) and then in sb3_cq.wrappers.action_repeat.ActionRepeat, so each
# correction is held for 4 environment steps (DQN's frame skip, fixed before any run of this form, not
# tuned): one step's correction of Pendulum's 0.05 s step changes the return too little for a map of
# units to tell the actions apart (sb3_cq.wrappers.action_repeat's docstring, benchmarks/results/action_gap.md).
# Everything else is caq_residual.yml's entry (Table 1, k_r in shares of each observation dimension's range).
# Budget: n_timesteps counts CAQ's decisions: 50,000 decisions are 200,000 environment steps, ten times
# RL Zoo's SAC budget on this id (20,000), chosen from exploratory runs of this form (not committed) in
# which CAQ's evaluation return was still at the reflex's after 20,000 decisions (80,000 environment steps).
#   python -m sb3_cq.zoo train --algo caq --env Pendulum-v1 -conf residual_repeat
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
    - sb3_cq.wrappers.action_repeat.ActionRepeat:
        repeat: 4
