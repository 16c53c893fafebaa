"""Residual policy learning on top of a reflex: the agent learns a correction added to the reflex's action.

Residual policy learning (Silver, Allen, Tenenbaum & Kaelbling, "Residual Policy Learning", 2018;
Johannink et al., "Residual Reinforcement Learning for Robot Control", ICRA 2019) starts a learner from
an existing controller: the executed action is the controller's action plus a learned residual. Here the
controller is a reflex (any callable from an observation to an action of a ``Box`` space, e.g. the
wall-following robot's ``env.unwrapped.reflex``), so a standard continuous-action learner such as SAC
starts, like CAQ, from the reflex's competence instead of from scratch.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

#: The default correction range, as a fraction of the action's range (see :class:`ResidualReflexWrapper`).
DEFAULT_SCALE = 0.5


class ResidualReflexWrapper(gym.Wrapper):
    """The agent's action ``a_r`` in ``[-1, 1]^n`` is a correction of the reflex's action: the inner env
    executes ``clip(reflex(obs) + scale * half_range * a_r, low, high)``, where ``low``/``high`` are the
    inner env's ``Box`` bounds and ``half_range = (high - low) / 2`` (so for a ``[-1, 1]`` Box, as in
    ``WallFollowing-v1``, it is ``clip(reflex(obs) + scale * a_r, -1, 1)``).

    Observations, rewards and infos pass through unchanged; ``obs`` is the observation the agent acts on
    (the last one returned by ``reset``/``step``). A zero correction executes exactly the reflex's action.

    :param env: an env with a ``Box`` action space
    :param reflex: a callable from one observation to an action of ``env.action_space`` (array-like of
        its shape); it must not change state between calls that matter to the env (it is called once
        per step, on the current observation)
    :param scale: the largest correction, as a fraction of the action's range (> 0). Default 0.5: the
        correction can reach half the action range (±0.5 of a [-1, 1] Box, ±15° of the wall-following
        robot's ±30° steering, the spacing between the reflex's discrete actions), so the learner can
        move the reflex's action to a neighbouring one or anywhere between, but cannot turn it round:
        a correction as large as the whole range would let a random initial policy (SAC's is
        zero-mean with a wide spread) ignore the reflex, and residual learning would lose its head
        start, while a much smaller one could not fix a reflex that picks the wrong action. With
        ``scale >= 1`` every action of the Box is reachable from any reflex action.
    """

    def __init__(self, env: gym.Env, reflex: Callable[[Any], Any], scale: float = DEFAULT_SCALE) -> None:
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box):
            raise TypeError(f"ResidualReflexWrapper needs a Box action space, got {space!r}")
        if not callable(reflex):
            raise TypeError(f"reflex must be a callable obs -> action, got {reflex!r}")
        number = isinstance(scale, int | float | np.floating) and not isinstance(scale, bool)
        if not number or not np.isfinite(scale) or scale <= 0:
            raise ValueError(f"scale must be a finite number > 0, got {scale!r}")
        if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
            raise ValueError(f"the action space must be bounded, got {space!r}")
        self.reflex = reflex
        self.scale = float(scale)
        self._low = space.low.astype(np.float64)
        self._high = space.high.astype(np.float64)
        self._half_range = (self._high - self._low) / 2.0
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=space.shape, dtype=np.float32)
        self.obs: Any = None

    def reflex_action(self, obs: Any) -> np.ndarray:
        """The reflex's action for ``obs`` as an array of the inner action space's shape."""
        inner = self.env.action_space
        return np.asarray(self.reflex(obs), dtype=inner.dtype).reshape(inner.shape)

    def action(self, correction: Any) -> np.ndarray:
        """The action executed for the agent's ``correction`` at the current observation."""
        a_r = np.asarray(correction, dtype=np.float64).reshape(self.action_space.shape)
        if not np.all(np.isfinite(a_r)):
            raise ValueError(f"the correction must be finite, got {correction!r}")
        a_r = np.clip(a_r, -1.0, 1.0)
        base = self.reflex_action(self.obs)
        if not np.any(a_r):
            return base  # exactly the reflex's action, bit for bit
        inner = self.env.action_space
        executed = np.clip(
            base.astype(np.float64) + self.scale * self._half_range * a_r, self._low, self._high
        )
        return executed.astype(inner.dtype)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.obs = obs
        return obs, info

    def step(self, correction):
        obs, reward, terminated, truncated, info = self.env.step(self.action(correction))
        self.obs = obs
        return obs, reward, terminated, truncated, info
