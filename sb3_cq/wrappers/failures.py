"""A task's terminations read as the paper's failures: ``info["failure"] = True`` on every terminating step.

The paper's failure is the robot leaving its lane (section 4): the env reports it in ``info["failure"]``
and ``ContinuousActionQ`` acts on it in two ways. Step 4 inserts a unit at a failure state, and
``reflex_yields_at_failures`` has each unit close R's lead over its best fixed action in proportion to its
trace on R (``sb3_cq.learners.reflex_column``). Gymnasium's tasks report no failures. On a task whose every
termination is a failure this wrapper says so. On CartPole-v1 every termination is a failure (the pole
fell or the cart left the track), so there the reflex's column can learn where the reflex fails. A
terminal state is not classified (there is no next decision), so only the yield acts at it.

A task whose termination can also be a success needs ``failure_below``: a termination is then a failure
only when its step's reward is below that value. LunarLanderContinuous-v3 terminates when the lander
crashes or flies off (that step pays −100, its documentation says) and when it comes to rest (+100). There
``failure_below=-50`` separates the two, a value read from the task's reward definition. Not for
MountainCarContinuous-v0, whose only termination is reaching the flag. A truncation (a time limit) is not a
failure. An env that already reports ``info["failure"]`` keeps its own value.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from sb3_cq.common.validation import finite_number

__all__ = ["TerminationFailure"]


class TerminationFailure(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Every terminating step reports ``info["failure"] = True`` (learner_gym round 36).

    :param env: a Gymnasium env whose terminations are failures (CartPole-v1)
    :param failure_below: None (every termination is a failure), or a number: only a termination whose step's
        reward is below it is (LunarLanderContinuous-v3: −50, between a crash's −100 and a landing's +100)
    """

    def __init__(self, env: gym.Env, failure_below: float | None = None) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, failure_below=failure_below)  # gym.make(env.spec)
        super().__init__(env)
        self.failure_below = None if failure_below is None else finite_number("failure_below", failure_below)

    def step(self, action: Any):  # Gymnasium's (obs, reward, terminated, truncated, info)
        obs, reward, terminated, truncated, info = self.env.step(action)
        below = self.failure_below is None or float(reward) < self.failure_below
        if terminated and below and "failure" not in info:
            info = {**info, "failure": True}
        return obs, reward, terminated, truncated, info
