"""A decision interval for the learner: each action is held for ``repeat`` environment steps.

Not in the paper. Millán, Posenato & Dedieu (2002) let the robot choose a new command at every control
cycle of the Nomad 200, where one command changes the robot's situation measurably. On a task sampled
much finer than that, such as ``Pendulum-v1`` (dt = 0.05 s), the advantage of one step's action over another
is a tiny fraction of the Q-values a map of units must tell apart: from the swing-up states of the shipped
``PendulumReflex``, one step of CAQ's largest correction changes the discounted return by 1-3 % of its size on
average (``python -m benchmarks.scripts.action_gap``, ``benchmarks/results/action_gap.md``: 0.81 in 57 at γ =
0.92, 3.40 in 119 at γ = 0.98). Repeating each decision for ``repeat`` steps, as DQN's frame skip does (Mnih
et al., "Human-level control through deep reinforcement learning", Nature 2015: k = 4), makes each decision's
effect larger (4.03 and 5.78 for k = 4, γ per decision, in the same table) and the horizon ``repeat`` times
shorter in decisions, at the cost of a coarser control.

Used with :class:`sb3_cq.ResidualReflexWrapper` inside it (``ActionRepeat(ResidualReflexWrapper(env))``,
the order of a zoo YAML's ``env_wrapper`` list), the reflex still acts at every environment step, on the
current observation: only the learner's correction is held. That is how ``-conf residual_repeat`` runs
CAQ on Pendulum-v1 (``sb3_cq/zoo/hyperparams/caq_residual_repeat.yml``, docs/gym-tasks.md).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["ActionRepeat"]


class ActionRepeat(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Each ``step(action)`` runs ``action`` for up to ``repeat`` steps of the inner env.

    The returned reward is the (undiscounted) sum of the inner steps' rewards, the observation and info
    are the last inner step's; the repeat stops early at a termination, a truncation, or an inner step
    whose info has ``failure=True`` (the wall-following robot's failure signal, which the learner must see
    at the step it happens). ``info["repeated_steps"]`` is the number of inner steps taken. The learner's
    discount γ then applies per decision, not per environment step, and its ``total_timesteps`` counts
    decisions: ``repeat`` decisions' worth of environment steps each (a ``Monitor`` inside this wrapper,
    as SB3's ``make_vec_env(..., wrapper_class=...)`` and RL Zoo put it, still records every environment
    step and the env's own returns).

    :param env: any Gymnasium env
    :param repeat: the number of environment steps per decision, an int >= 1 (1: no change)
    """

    def __init__(self, env: gym.Env, repeat: int = 4) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, repeat=repeat)  # gym.make(env.spec) rebuilds it
        super().__init__(env)
        if isinstance(repeat, bool) or not isinstance(repeat, int | np.integer) or repeat < 1:
            raise ValueError(f"repeat must be an int >= 1, got {repeat!r}")
        self.repeat = int(repeat)

    def step(self, action: Any):
        total = 0.0
        taken = 0
        while taken < self.repeat:
            obs, reward, terminated, truncated, info = self.env.step(action)
            taken += 1
            total += float(reward)
            if terminated or truncated or info.get("failure", False):
                break
        info = {**info, "repeated_steps": taken}
        return obs, total, terminated, truncated, info
