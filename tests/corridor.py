"""A tiny env for the SB3 contract tests of ContinuousActionQ: a robot keeping to the middle of a corridor.

Box(16) observations in [0, 1] (Gaussian bumps of the lateral offset), Box(-1, 1, (1,)) or Discrete(5)
actions, the wall-following env's info keys, and a picklable ``reflex`` with ``get_params()``.
"""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit

from sb3_cq.serialization import register_safe_class

CENTRES = np.linspace(-1.0, 1.0, 16)
STEPS = np.linspace(-1.0, 1.0, 5)


@register_safe_class  # a user's own reflex: model files may name it (sb3_cq.serialization's allowlist)
class CorridorReflex:
    """Steer back toward the middle (a track-boundary reflex): action = clip(-gain · offset)."""

    def __init__(self, gain: float = 1.5, discrete: bool = False) -> None:
        self.gain, self.discrete = float(gain), bool(discrete)

    def get_params(self) -> dict:
        return {"gain": self.gain, "discrete": self.discrete}

    def __eq__(self, other: object) -> bool:
        return isinstance(other, CorridorReflex) and self.get_params() == other.get_params()

    def __call__(self, obs: np.ndarray) -> np.ndarray | int:
        obs = np.asarray(obs, dtype=np.float64)
        offset = (obs @ CENTRES) / np.maximum(obs.sum(axis=-1), 1e-9)
        u = np.clip(-self.gain * offset, -1.0, 1.0)
        if self.discrete:
            idx = np.abs(STEPS[None, :] - np.atleast_1d(u)[:, None]).argmin(axis=1)
            return int(idx[0]) if obs.ndim == 1 else idx.astype(np.int64)
        return u.reshape(-1, 1).astype(np.float32) if obs.ndim == 2 else np.array([u], dtype=np.float32)


class CorridorEnv(gym.Env):
    """Lateral offset p in [-1, 1]; p' = p + 0.25 u + drift + noise; failure when |p| > 0.8."""

    metadata: ClassVar[dict] = {"render_modes": []}

    def __init__(self, discrete: bool = False) -> None:
        self.discrete = discrete
        self.observation_space = spaces.Box(0.0, 1.0, (16,), np.float32)
        self.action_space = spaces.Discrete(5) if discrete else spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.reflex = CorridorReflex(discrete=discrete)
        self.p = 0.0
        self.failures = 0

    def _obs(self) -> np.ndarray:
        return np.exp(-((self.p - CENTRES) ** 2) / 0.05).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.p = float(self.np_random.uniform(-0.5, 0.5))
        self.failures = 0
        self.steer_total = 0.0
        return self._obs(), {}

    def step(self, action):
        u = float(STEPS[int(action)]) if self.discrete else float(np.asarray(action).reshape(-1)[0])
        self.p += 0.25 * u + 0.05 + float(self.np_random.normal(0.0, 0.03))
        failure = abs(self.p) > 0.8
        if failure:
            self.failures += 1
            self.p = float(np.sign(self.p) * 0.6)
        self.steer_total += abs(30.0 * u)
        reward = -3.0 if failure else (0.1 if abs(self.p) < 0.3 and abs(u) < 0.2 else 0.0)
        info = {
            "failure": failure,
            "collision": False,
            "steer_deg": 30.0 * u,
            "failures": self.failures,
            "collisions": 0,
            "steer_total_deg": self.steer_total,
        }
        return self._obs(), reward, False, False, info


def make_corridor(discrete: bool = False, max_steps: int = 50) -> gym.Env:
    return TimeLimit(CorridorEnv(discrete), max_episode_steps=max_steps)
