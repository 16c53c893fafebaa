"""The learning check of issue 3: continuous discounted CAQ against the reflex-only robot on WallFollowing-v1.

For each seed, CAQ (the paper's Table 1 defaults) learns for ``--steps`` steps (40 episodes of 250 steps
for the default 10,000) and the failures of each episode are recorded; the reflex-only robot runs the same
number of episodes from the same seed. It prints, per seed, the reflex-only robot's mean failures per
episode, CAQ's mean over its first and over its last 5 episodes, and whether CAQ's last 5 beat the reflex.

    .venv/bin/python benchmarks/learning_check.py                 # seeds 0 1 2, 10,000 steps
    .venv/bin/python benchmarks/learning_check.py --seeds 0 1 2 3 4 --steps 50000
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
import wallfollow  # noqa: F401  (registers the env ids)
from stable_baselines3.common.monitor import Monitor

from sb3_cq import ContinuousActionQ

ENV_ID = "WallFollowing-v1"
WINDOW = 5  # [episodes] compared at the start and at the end of learning


def caq_failures(seed: int, steps: int, **kwargs) -> np.ndarray:
    """Failures of each episode while CAQ (continuous, discounted unless overridden) learns."""
    env = Monitor(gym.make(ENV_ID), info_keywords=("failures",))
    model = ContinuousActionQ("ITPMPolicy", env, seed=seed, stats_window_size=10**6, **kwargs)
    model.learn(steps)
    return np.array([ep["failures"] for ep in model.ep_info_buffer], dtype=float)


def reflex_failures(seed: int, episodes: int) -> np.ndarray:
    """Failures of each episode of the reflex-only robot (the env's own reflex steers every step)."""
    env = gym.make(ENV_ID)
    reflex = env.unwrapped.reflex
    obs, _ = env.reset(seed=seed)
    out = []
    for _ in range(episodes):
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(reflex(obs))
            done = terminated or truncated
        out.append(info["failures"])
        obs, _ = env.reset()
    return np.array(out, dtype=float)


def check(seed: int, steps: int) -> dict[str, float]:
    caq = caq_failures(seed, steps)
    reflex = reflex_failures(seed, len(caq))
    return {
        "seed": seed,
        "episodes": len(caq),
        "reflex_mean": float(reflex.mean()),
        "caq_first": float(caq[:WINDOW].mean()),
        "caq_last": float(caq[-WINDOW:].mean()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--steps", type=int, default=10_000)
    args = parser.parse_args()
    print(f"failures per episode on {ENV_ID}, CAQ continuous discounted, {args.steps} steps")
    print("seed  episodes  reflex-only  CAQ first 5  CAQ last 5  CAQ last 5 < reflex")
    for seed in args.seeds:
        r = check(seed, args.steps)
        print(
            f"{r['seed']:>4}  {r['episodes']:>8}  {r['reflex_mean']:>11.2f}  {r['caq_first']:>11.2f}  "
            f"{r['caq_last']:>10.2f}  {'yes' if r['caq_last'] < r['reflex_mean'] else 'no'}"
        )


if __name__ == "__main__":
    main()
