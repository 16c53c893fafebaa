"""The reflex-only robot following the walls: ``python -m wallfollow.demo``.

Runs the built-in reflexes (no learning) for a few 250-step episodes, prints each episode's metrics
(the paper's failures, reward and steering, plus collisions and the true distance kept from the
walls) and writes a top view with every episode's trajectory to a PNG file whose path it prints.
Needs the ``render`` extra (pygame, imageio).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import cast

import gymnasium as gym
import numpy as np

import wallfollow

DEFAULT_OUT = Path("demo_output") / "wallfollow_reflex.png"
PATH_COLOURS = [(60, 60, 200), (200, 60, 160), (0, 140, 140), (200, 120, 0), (100, 100, 100)]


def run_episode(env: gym.Env, seed: int) -> tuple[dict, np.ndarray, np.ndarray]:
    """One reflex-only episode: (metrics, trajectory (N, 2) [m], failure points (K, 2) [m])."""
    row = wallfollow.run_reflex_episode(env, seed, keep_trajectory=True)
    metrics = {
        "seed": seed,
        "steps": row["length"],
        "failures": row["failures"],
        "reward": row["reward"],
        "steer_total_deg": row["steer_deg"],
        "collisions": row["collisions"],
        "min_true_distance": row["min_true_distance"],
        "in_lane": row["in_lane"],
    }
    return metrics, row["trajectory"], row["failure_points"]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Run the reflex-only wall-following robot, draw its paths.")
    parser.add_argument("--env", default="WallFollowing-v1", choices=sorted(wallfollow.ENV_IDS))
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode (then +1, +2, ...)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="PNG file to write")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be >= 1")
    try:
        import imageio.v3 as iio
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise SystemExit("the demo needs the 'render' extra: pip install 'sb3-cq[render]'") from exc

    env = gym.make(args.env)
    print(f"{args.env}: reflex-only robot (avoid-obstacle + track-boundary), {args.episodes} episodes")
    header = ("seed", "failures", "reward", "steer [deg]", "collisions", "min d [m]")
    print("{:>5} {:>8} {:>8} {:>11} {:>10} {:>9}".format(*header))
    paths, fails = [], []
    for k in range(args.episodes):
        m, path, failed = run_episode(env, args.seed + k)
        paths.append(path)
        fails.append(failed)
        print(
            f"{m['seed']:>5} {m['failures']:>8} {m['reward']:>8.1f} {m['steer_total_deg']:>11.1f} "
            f"{m['collisions']:>10} {m['min_true_distance']:>9.3f}"
        )
    failures = np.concatenate(fails).reshape(-1, 2)
    title = (
        f"{args.env}: the reflexes' paths over {args.episodes} episode(s) (seeds {args.seed}.."
        f"{args.seed + args.episodes - 1}), {len(failures)} failure(s)"
    )
    image = cast(wallfollow.WallFollowingEnv, env.unwrapped).draw(paths=paths, failures=failures, title=title)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(args.out, image)
    print(f"top view (trajectories, failures as rings, final pose and grid): {args.out.resolve()}")


if __name__ == "__main__":
    main()
