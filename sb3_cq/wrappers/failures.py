"""A task's terminations read as the paper's failures: ``info["failure"] = True`` on every terminating step.

The paper's failure is the robot leaving its lane (section 4): the env reports it in ``info["failure"]``
and ``ContinuousActionQ`` acts on it in two ways. Step 4 inserts a unit at a failure state, and
``reflex_yields_at_failures`` has each unit close R's lead over its best fixed action in proportion to its
trace on R (``sb3_cq.learners.reflex_column``). Gymnasium's tasks report no failures. On a task whose every
termination is a failure this wrapper says so. On CartPole-v1 every termination is a failure (the pole
fell or the cart left the track), so there the reflex's column can learn where the reflex fails. A
terminal state is not classified (there is no next decision), so only the yield acts at it.

Not for a task whose termination can also be a success: LunarLanderContinuous-v3 terminates when the
lander comes to rest as well as when it crashes, and MountainCarContinuous-v0 when the car reaches the
flag. A truncation (a time limit) is not a failure. An env that already reports ``info["failure"]`` keeps its
own value.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

__all__ = ["TerminationFailure"]


class TerminationFailure(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Every terminating step reports ``info["failure"] = True`` (learner_gym round 36).

    :param env: a Gymnasium env whose terminations are failures (CartPole-v1)
    """

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)  # gym.make(env.spec) rebuilds it
        super().__init__(env)

    def step(self, action: Any):  # Gymnasium's (obs, reward, terminated, truncated, info)
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated and "failure" not in info:
            info = {**info, "failure": True}
        return obs, reward, terminated, truncated, info
