"""Residual policy learning on top of a reflex: the agent learns a correction added to the reflex's action.

Residual policy learning (Silver, Allen, Tenenbaum & Kaelbling, "Residual Policy Learning", 2018;
Johannink et al., "Residual Reinforcement Learning for Robot Control", ICRA 2019) starts a learner from
an existing controller: the executed action is the controller's action plus a learned residual. Here the
controller is a reflex (any callable from an observation to an action of a ``Box`` space, e.g. the
wall-following robot's ``env.unwrapped.reflex``), so a standard continuous-action learner such as SAC
starts, like CAQ, from the reflex's competence instead of from scratch.

The wrapped env's own reflex (its ``reflex`` attribute, which ``ContinuousActionQ`` takes when given
none) is :class:`ZeroCorrection`: in the wrapper's action space, "do what the reflex does" is the zero
correction. So CAQ on the wrapper (``ContinuousActionQ(env=ResidualReflexWrapper(env))``) inserts every
unit with the zero correction as its favoured action: it starts exactly from the reflex however coarse
its map, and its M discrete actions become M corrections of the reflex's action. This is how the tuned
settings for Pendulum-v1 and MountainCarContinuous-v0 use CAQ (``sb3_cq/zoo/hyperparams/caq_tuned.yml``,
``env_wrapper``; docs/gym-tasks.md): a crude reflex that is a continuous function of the observation
(a PD rule, a bang-bang switch on a sign) is copied unit by unit into a map of receptive field k_r only
as well as a piecewise-constant function can copy it, which on these tasks costs more than learning
gains (measured in ``benchmarks/results/tuning/gym_tasks-paper.md``); the residual form keeps the reflex
exact and learns only what to add to it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["DEFAULT_SCALE", "ResidualReflexWrapper", "ZeroCorrection"]

#: The default correction range, as a fraction of the action's range (see :class:`ResidualReflexWrapper`).
DEFAULT_SCALE = 0.5


class ZeroCorrection:
    """The reflex of a :class:`ResidualReflexWrapper`'s env: the zero correction, whatever the observation.

    A picklable value object rebuilt from ``get_params()`` (a model file stores it as plain data).

    :param size: the number of action dimensions n (the wrapper's action space is ``[-1, 1]^n``)
    """

    def __init__(self, size: int = 1) -> None:
        if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 1:
            raise ValueError(f"size must be an int >= 1, got {size!r}")
        self.size = int(size)

    def get_params(self) -> dict[str, int]:
        """The constructor arguments as plain JSON values."""
        return {"size": self.size}

    def __call__(self, observation: Any) -> np.ndarray:
        obs = np.asarray(observation)
        if obs.ndim >= 2:  # a batch (n, ...): one zero correction per observation
            return np.zeros((obs.shape[0], self.size), dtype=np.float32)
        return np.zeros(self.size, dtype=np.float32)

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.size == self.size

    def __hash__(self) -> int:
        return hash((type(self).__name__, self.size))

    def __repr__(self) -> str:
        return f"ZeroCorrection(size={self.size})"


def env_reflex(env: gym.Env, wrapper: str = "ResidualReflexWrapper") -> Callable[[Any], Any]:
    """The reflex of ``env``: its ``reflex`` attribute, else the one ``sb3_cq.reflexes.gym_tasks`` ships
    for its id.

    :param env: the env a wrapper is built on
    :param wrapper: the wrapper's name, for the error message ("pass the reflex to <wrapper>")
    :raises ValueError: when the env has neither
    """
    reflex = getattr(env.unwrapped, "reflex", None)
    if reflex is not None:
        return reflex
    from sb3_cq.reflexes.gym_tasks import shipped_reflex

    env_id = env.spec.id if env.spec is not None else None
    return shipped_reflex(env_id, f"pass the reflex to {wrapper}")


class ResidualReflexWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """The agent's action ``a_r`` in ``[-1, 1]^n`` is a correction of the reflex's action: the inner env
    executes ``clip(reflex(obs) + scale * half_range * a_r, low, high)``, where ``low``/``high`` are the
    inner env's ``Box`` bounds and ``half_range = (high - low) / 2`` (so for a ``[-1, 1]`` Box, as in
    ``WallFollowing-v1``, it is ``clip(reflex(obs) + scale * a_r, -1, 1)``).

    Observations, rewards and infos pass through unchanged; ``obs`` is the observation the agent acts on
    (the last one returned by ``reset``/``step``). A zero correction executes exactly the reflex's action.

    :param env: an env with a ``Box`` action space
    :param reflex: a callable from one observation to an action of ``env.action_space`` (array-like of
        its shape); it must not change state between calls that matter to the env (it is called once
        per step, on the current observation). None (the default, usable from a zoo YAML's
        ``env_wrapper``) takes the env's ``reflex`` attribute, or the reflex ``sb3_cq.reflexes.gym_tasks``
        ships for its id. It is kept as ``base_reflex``; the wrapper's own ``reflex`` is
        :class:`ZeroCorrection` (the reflex's action, in the wrapper's action space).
    :param scale: the largest correction, as a fraction of the action's range (> 0). Default 0.5: the
        correction can reach half the action range (±0.5 of a [-1, 1] Box, ±15° of the wall-following
        robot's ±30° steering, the spacing between the reflex's discrete actions), so the learner can
        move the reflex's action to a neighbouring one or anywhere between, but cannot turn it round:
        a correction as large as the whole range would let a random initial policy (SAC's is
        zero-mean with a wide spread) ignore the reflex, and residual learning would lose its head
        start, while a much smaller one could not fix a reflex that picks the wrong action. With
        ``scale >= 1`` every action of the Box is reachable from any reflex action.
    """

    def __init__(
        self, env: gym.Env, reflex: Callable[[Any], Any] | None = None, scale: float = DEFAULT_SCALE
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, reflex=reflex, scale=scale)  # env.spec rebuilds it
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box):
            raise TypeError(f"ResidualReflexWrapper needs a Box action space, got {space!r}")
        if reflex is None:
            reflex = env_reflex(env)
        if not callable(reflex):
            raise TypeError(f"reflex must be a callable obs -> action, got {reflex!r}")
        number = isinstance(scale, int | float | np.floating) and not isinstance(scale, bool)
        if not number or not np.isfinite(scale) or scale <= 0:
            raise ValueError(f"scale must be a finite number > 0, got {scale!r}")
        if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
            raise ValueError(f"the action space must be bounded, got {space!r}")
        self.base_reflex = reflex
        self.scale = float(scale)
        self._low = space.low.astype(np.float64)
        self._high = space.high.astype(np.float64)
        self._half_range = (self._high - self._low) / 2.0
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=space.shape, dtype=np.float32)
        self.reflex = ZeroCorrection(int(np.prod(space.shape)))
        self.obs: Any = None

    def reflex_action(self, obs: Any) -> np.ndarray:
        """The reflex's action for ``obs`` as an array of the inner action space's shape."""
        inner = self.env.action_space
        return np.asarray(self.base_reflex(obs), dtype=inner.dtype).reshape(inner.shape)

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
