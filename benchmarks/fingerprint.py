"""SHA-256 of the map and of the rewards after learning, on the 4 variants x 2 seeds: the behaviour check of
a change that must not change behaviour (a refactoring, a speed-up). Run it before and after; the lines
must be equal.

    python -m benchmarks.fingerprint [--steps 3000]
"""

from __future__ import annotations

import hashlib

import gymnasium as gym
import numpy as np
import wallfollow  # noqa: F401
from stable_baselines3.common.callbacks import BaseCallback

from sb3_cq import ContinuousActionQ

VARIANTS = (
    ("continuous", "discounted"),
    ("continuous", "average"),
    ("discrete", "discounted"),
    ("discrete", "average"),
)


class Rewards(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.rewards: list[float] = []

    def _on_step(self) -> bool:
        self.rewards.append(float(self.locals["rewards"][0]))
        return True


def fingerprint(action_mode: str, reward_mode: str, seed: int, steps: int = 3000) -> str:
    env_id = "WallFollowing-v1" if action_mode == "continuous" else "WallFollowingDiscrete-v1"
    env = gym.make(env_id)
    model = ContinuousActionQ("ITPMPolicy", env, action_mode=action_mode, reward_mode=reward_mode, seed=seed)
    cb = Rewards()
    model.learn(steps, callback=cb)
    itpm = model.policy.itpm
    h = hashlib.sha256()
    arrays = (itpm.positions, itpm.q_values, itpm.traces, np.array(sorted(itpm.edges)), np.array(cb.rewards))
    for array in arrays:
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args(argv)
    for action_mode, reward_mode in VARIANTS:
        for seed in (0, 1):
            print(action_mode, reward_mode, seed, fingerprint(action_mode, reward_mode, seed, args.steps))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
