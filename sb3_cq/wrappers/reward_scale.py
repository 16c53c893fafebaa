"""The learner's reward in the paper's units: ``z' = scale * (z + offset)``.

Not a change of the task: on a task whose episodes have a fixed length (``Pendulum-v1``: 200 steps, no
termination), adding a constant to every reward and multiplying by a positive one changes no policy's
ranking. It changes what two of the paper's rules do, because both are written in the reward's units:

- **Section 2.1, the bias of a new unit.** The reflex's action gets Q = k_q (Table 1: 3.0), the other
  actions uniform values in [0, k_q/2]. In the paper's task the reward is 0.1 in the lane, -3.0 outside
  it, 0 otherwise (section 4), and the reflex alone earns about -11.5 in 250 steps (-0.05 per step):
  where the reflex does well its action's value stays near 0.1/(1 - γ) = 2 > k_q/2, so it keeps being
  chosen; where it fails the value falls below the others' and only there the learner tries them. On a
  task whose every reward is negative (Pendulum's is -(θ² + 0.1 θ̇² + 0.001 u²) <= 0), every action
  that is taken falls below every action that is not, in every unit: the learner tries every action
  everywhere, including where the reflex is already right.
- **Section 3.2, the continuous blend.** The neighbours' weights are 1 / (2 + ΔQ²), where ΔQ is the
  difference of two Q-values in the reward's units: with Q-values in the hundreds (Pendulum's returns)
  the weights are about 0 and the continuous action is the best discrete one, the blend's exploration
  around it gone.

So the wrapper puts the reward into the paper's regime, with both constants set from the task's reward
definition and the reflex's own score, before any learner is measured on it (``caq_residual_scaled.yml``):
``offset`` minus the reflex's mean reward per step (the reflex then earns about 0 per step, as the
paper's does), ``scale`` the paper's reward width (3.1 = 0.1 - (-3.0)) over the width of one decision's
reward. The learner sees ``z'``; a ``Monitor`` (or gymnasium's ``RecordEpisodeStatistics``) inside
this wrapper (SB3's ``make_vec_env(..., wrapper_class=...)`` and RL Zoo put it there) records the env's
own returns, which are what every evaluation reports.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from sb3_cq.common.validation import finite_number

__all__ = ["AffineReward"]


class AffineReward(gym.RewardWrapper, gym.utils.RecordConstructorArgs):
    """Every reward becomes ``scale * (reward + offset)`` (the env's own return: a recorder inside it).

    :param env: any Gymnasium env
    :param offset: added to the env's reward before scaling (in the env's reward units)
    :param scale: the factor, a finite number > 0 (a negative one would turn the task around)
    """

    def __init__(self, env: gym.Env, offset: float = 0.0, scale: float = 1.0) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, offset=offset, scale=scale)  # gym.make(env.spec)
        super().__init__(env)
        self.offset = finite_number("offset", offset)
        self.scale = finite_number("scale", scale)
        if self.scale <= 0.0:
            raise ValueError(f"scale must be > 0 (a negative scale would reward the opposite), got {scale!r}")

    def reward(self, reward: Any) -> float:
        return self.scale * (float(reward) + self.offset)
