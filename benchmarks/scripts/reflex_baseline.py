"""The reflex-only robot over 100 episodes in each room: the baseline the paper reports (section 4).

    python -m benchmarks.scripts.reflex_baseline [--episodes 100]

For each room (``WallFollowing-v1``, ``WallFollowingFurnished-v1``), each reflex (``reflex="paper"``, the
v1 default, and ``reflex="safe"``, the v0 one) and each sensing mode (the default occupancy grid; exact
"ideal" sector distances for reference), runs 250-step episodes with seeds 0..N-1 driven only by
``env.unwrapped.reflex`` (``wallfollow.run_reflex_episode``) and reports per-episode failures, reward
and steering (the paper's three criteria), collisions, and, from the true geometry, the closest approach
to any wall and the share of steps whose true distance lies inside the lane. Writes
``benchmarks/results/reflex_baseline.md`` and prints it.

The paper's reflex robot, in its own simulator, scored on average 7 failures, -11.5 reward and 1220°
of steering per episode. Our world is not the paper's simulator, so our numbers differ.
"""

from __future__ import annotations

import argparse
import itertools
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import wallfollow
from wallfollow import run_reflex_episode

from benchmarks.paths import RESULTS

OUT = RESULTS / "reflex_baseline.md"
PAPER = {"failures": 7.0, "reward": -11.5, "steer": 1220.0}  # per 250-step episode (paper, section 4)
ROOMS = ("WallFollowing-v1", "WallFollowingFurnished-v1")
REFLEX_NAMES = ("paper", "safe")
KEYS = {"failures": "failures", "reward": "reward", "steer": "steer_deg", "collisions": "collisions",
        "min_d": "min_true_distance", "in_lane": "in_lane"}  # fmt: skip


def episodes(env_id: str, sensing: str, n: int, reflex: str = "paper") -> dict[str, np.ndarray]:
    env = gym.make(env_id, sensing=sensing, reflex=reflex)
    rows = [run_reflex_episode(env, seed=seed) for seed in range(n)]
    env.close()
    return {k: np.asarray([row[key] for row in rows], dtype=float) for k, key in KEYS.items()}


def fmt(x: np.ndarray, digits: int = 1) -> str:
    return f"{x.mean():.{digits}f} ± {x.std(ddof=1):.{digits}f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    t0 = time.perf_counter()
    rows = []
    for reflex, env_id, sensing in itertools.product(REFLEX_NAMES, ROOMS, ("grid", "ideal")):
        r = episodes(env_id, sensing, args.episodes, reflex)
        f = r["failures"]
        rows.append(
            f"| {env_id} | {reflex} | {sensing} | {fmt(f)} | {int(f.max())} "
            f"| {int((f > 0).sum())}/{args.episodes} "
            f"| {fmt(r['reward'])} | {fmt(r['steer'], 0)} | {int(r['collisions'].sum())} "
            f"| {r['min_d'].min():.3f} | {100 * r['in_lane'].mean():.1f} % |"
        )
    lines = [
        "# Reflex-only robot: 100-episode baseline",
        "",
        f"Written by `python -m benchmarks.scripts.reflex_baseline --episodes {args.episodes}` "
        f"(wallfollow {wallfollow.__version__}, Python {platform.python_version()}, "
        f"{time.perf_counter() - t0:.0f} s). Seeds 0..{args.episodes - 1}, 250 steps per episode, actions "
        "from `env.unwrapped.reflex` only; mean ± standard deviation over episodes.",
        "",
        "| env | reflex | sensing | failures / episode | max | episodes with a failure | reward / episode "
        "| steer [deg] / episode | collisions (total) | closest approach [m] | true distance in lane |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        f"| paper's simulator (section 4) | paper's | grid | {PAPER['failures']:.0f} | | | {PAPER['reward']} "
        f"| {PAPER['steer']:.0f} | 0 | | |",
        "",
        "Closest approach: the smallest true distance from the robot's centre to any wall over all episodes "
        "(the body radius is 0.25 m, so anything above it is no contact). True distance in lane: the share "
        "of steps whose geometric distance to the nearest obstacle lies in (r-, r+) = (0.5, 1.1) m; the "
        "reward and failures use the perceived distance, as in the paper.",
    ]
    text = "\n".join(lines) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
