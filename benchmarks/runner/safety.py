"""The safety count of each standard Gymnasium task, as a wrapper that every algorithm's env can carry.

The counts were fixed before measuring (:mod:`benchmarks.scripts.gym_reflexes`'s docstring):

- Pendulum-v1: steps with |θ| > 90° after the first step within 30° of upright (falls after a catch);
- MountainCarContinuous-v0: steps at the left wall (position at its minimum, -1.2, where the car stops);
- LunarLanderContinuous-v3: crashes, the episodes that end with the env's -100 (``game_over``: the body
  touched the ground, or |x| >= 1: off the screen); the other endings are a landing (``lander.awake``
  false) or the 1000-step limit;
- CartPole-v1: terminations (the pole beyond 12° or the cart beyond ±2.4), split between the two.

:class:`SafetyCounter` adds the running count of the episode to every step's ``info`` (``info["safety"]``,
and each part of a split as ``info["safety_<part>"]``), so the last step of an episode holds the
episode's totals. It only reads observations and the env's own state, never changes a step, and sits
under any agent-side wrapper (a residual correction, or CAQ's grid of discrete actions on LunarLander,
acts on the same observations and executes a Box action underneath), in a ``VecEnv`` as
``wrapper_class`` of ``make_vec_env`` (one counter per env) as in a single evaluation env.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["SAFETY", "SPLITS", "SafetyCounter", "episode_columns", "theta_deg"]

#: The safety count of each task, as the reports name it.
SAFETY = {
    "Pendulum-v1": "steps past 90° after a catch",
    "MountainCarContinuous-v0": "steps at the left wall",
    "LunarLanderContinuous-v3": "crashes",
    "CartPole-v1": "terminations (pole / track)",
}
#: The parts each episode's ending is split into, beside the count (``info["safety_<part>"]``).
SPLITS = {
    "LunarLanderContinuous-v3": ("landed", "timed_out"),  # the endings that are not crashes
    "CartPole-v1": ("pole", "track"),  # the two kinds of termination (their sum is the count)
}

CATCH_DEG = 30.0  # [deg] within this of upright, the pendulum is caught
FALL_DEG = 90.0  # [deg] beyond this after a catch, a step counts
WALL_TOLERANCE = 1e-6  # [position units] MountainCar at its minimum position (-1.2)
OFF_SCREEN_X = 1.0  # LunarLander's |x| >= 1 ending (observation units), the env's own test


def theta_deg(obs: np.ndarray) -> float:
    """|θ| in degrees from Pendulum's observation (cos θ, sin θ, θ̇); 0 is upright."""
    return abs(math.degrees(math.atan2(float(obs[1]), float(obs[0]))))


def episode_columns(env_id: str) -> tuple[str, ...]:
    """The per-episode info keys the counter writes for ``env_id``."""
    return ("safety", *(f"safety_{part}" for part in SPLITS.get(env_id, ())))


class SafetyCounter(gym.Wrapper):
    """Counts the task's unsafe events of the running episode into ``info`` (module docstring).

    :param env: one of the envs in :data:`SAFETY` (its ``spec.id`` picks the count)
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        spec = env.unwrapped.spec
        self.env_id = spec.id if spec is not None else ""
        if self.env_id not in SAFETY:
            raise ValueError(f"no safety count for {self.env_id!r}: known tasks {sorted(SAFETY)}")
        self._count_step = _STEP_COUNTS.get(self.env_id)
        self._count_end = _END_COUNTS.get(self.env_id)
        self._reset_counts(None)

    def _reset_counts(self, obs: Any) -> None:
        self.counts = dict.fromkeys(episode_columns(self.env_id), 0)
        self.caught = False  # Pendulum: a step within CATCH_DEG of upright has happened
        self._obs = obs

    def reset(self, **kwargs: Any):
        obs, info = self.env.reset(**kwargs)
        self._reset_counts(obs)
        return obs, {**info, **self.counts}

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self._count_step is not None:
            self.counts["safety"] += self._count_step(self, obs)
        if (terminated or truncated) and self._count_end is not None:
            for key, value in self._count_end(self, obs, terminated).items():
                self.counts[key] += value
        self._obs = obs
        return obs, reward, terminated, truncated, {**info, **self.counts}


def _pendulum(counter: SafetyCounter, obs: np.ndarray) -> int:
    # The catch is judged on the state the step starts from, the fall on the state it ends in.
    counter.caught = counter.caught or theta_deg(counter._obs) <= CATCH_DEG
    return int(counter.caught and theta_deg(obs) > FALL_DEG)


def _mountain_car(counter: SafetyCounter, obs: np.ndarray) -> int:
    return int(float(obs[0]) <= counter.unwrapped.min_position + WALL_TOLERANCE)


def _lunar_lander(counter: SafetyCounter, obs: np.ndarray, terminated: bool) -> dict[str, int]:
    if not terminated:
        return {"safety_timed_out": 1}
    lander = counter.unwrapped
    if lander.game_over or abs(float(obs[0])) >= OFF_SCREEN_X:
        return {"safety": 1}
    return {"safety_landed": int(not lander.lander.awake)}


def _cart_pole(counter: SafetyCounter, obs: np.ndarray, terminated: bool) -> dict[str, int]:
    if not terminated:
        return {}
    pole = abs(float(obs[2])) > counter.unwrapped.theta_threshold_radians
    return {"safety": 1, "safety_pole": int(pole), "safety_track": int(not pole)}


_STEP_COUNTS = {"Pendulum-v1": _pendulum, "MountainCarContinuous-v0": _mountain_car}
_END_COUNTS = {"LunarLanderContinuous-v3": _lunar_lander, "CartPole-v1": _cart_pole}
