"""One reflex-only episode, the reference every comparison in this project starts from (paper, section 4:
"the performance of the robot when it only relies on the built-in reflexes").
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["run_reflex_episode"]


def run_reflex_episode(
    env: gym.Env,
    seed: int | None = None,
    reflex: Callable[[np.ndarray], Any] | None = None,
    keep_trajectory: bool = False,
    options: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Run one whole episode (until terminated or truncated) driven by a reflex alone.

    :param env: a wallfollow env (``gym.make(id)`` or the class), reset here with ``seed``
    :param seed: the episode's seed (``env.reset(seed=seed)``)
    :param reflex: the controller (observation -> action); None takes ``env.unwrapped.reflex``
    :param keep_trajectory: also return the poses and the failure points
    :param options: ``env.reset`` options (e.g. ``{"pose": (x, y, heading)}``)
    :return: ``reward`` (sum of z), ``length`` [steps], ``failures``, ``collisions``, ``steer_deg`` (sum of
        |a| [deg]), ``min_true_distance`` [m] and ``in_lane`` (share of steps whose true distance lies in
        the lane); with ``keep_trajectory``, ``trajectory`` (N, 2) [m] and ``failure_points`` (K, 2) [m]
    """
    base = env.unwrapped
    controller = reflex if reflex is not None else base.reflex  # type: ignore[attr-defined]
    obs, info = env.reset(seed=seed, options=options)
    total, length, done = 0.0, 0, False
    true_d: list[float] = []
    poses = [info["pose"][:2]]
    failure_points = []
    while not done:
        obs, reward, terminated, truncated, info = env.step(controller(obs))
        total += float(reward)
        length += 1
        done = terminated or truncated
        true_d.append(info["true_distance"])
        if keep_trajectory:
            poses.append(info["pose"][:2])
            if info["failure"]:
                failure_points.append(info["pose"][:2])
    d = np.asarray(true_d)
    row: dict[str, Any] = {
        "reward": total,
        "length": length,
        "failures": int(info["failures"]),
        "collisions": int(info["collisions"]),
        "steer_deg": float(info["steer_total_deg"]),
        "min_true_distance": float(d.min()),
        "in_lane": float(np.mean((d > base.r_minus) & (d < base.r_plus))),  # type: ignore[attr-defined]
    }
    if keep_trajectory:
        row["trajectory"] = np.asarray(poses, dtype=float)
        row["failure_points"] = np.asarray(failure_points, dtype=float).reshape(-1, 2)
    return row
