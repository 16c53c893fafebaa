"""The calibration of the "paper" reflex (``wallfollow.PaperReflex``) to the paper's starting point.

    python -m benchmarks.scripts.reflex_calibration [--episodes 100]

The paper's reflex-only robot scored 7 failures and 1,220° of steering per 250-step episode (section 4).
Issue "The paper's regime in our world" asks for a reflex in the paper's sense (avoid-obstacle +
track-boundary, easy to program, safe but inefficient) with 4-10 failures and 800-1,700° per episode
in the room and no collision in either room, chosen *before* any learner is measured on it.

The rules are fixed (``wallfollow.reflex.paper_reflex_index``: four rules); only their three distances
(avoid, near, far) [m] are calibrated. The candidates below are every setting tried, in the order they
were tried: rounds 1-2 were exploratory (40 episodes, a Python copy of the same four rules), round 3
was added after them, aimed at less steering, before anything was chosen; all are re-measured here
over the same 100 episodes. The rule of choice, fixed before round 3 was measured: among candidates
with no collision in the room, 4-10 mean failures and 800-1,700° mean steering, the one nearest the
paper's (7, 1,220°) in relative distance sqrt(((F - 7) / 7)² + ((S - 1220) / 1220)²). The chosen
candidate is then checked for collisions in the furnished room. ``wallfollow.reflex.PAPER_DISTANCES``
holds the choice; it was set once from this script's output and is never changed after a learner has
been measured on it.

Writes ``benchmarks/results/reflex_calibration.md`` and prints it.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import wallfollow
from wallfollow import PaperReflex, run_reflex_episode
from wallfollow.reflex import PAPER_DISTANCES

from benchmarks.paths import RESULTS

OUT = RESULTS / "reflex_calibration.md"
PAPER = {"failures": 7.0, "steer": 1220.0}  # the paper's reflex-only robot, per episode (section 4)
FAILURES_RANGE = (4.0, 10.0)
STEER_RANGE = (800.0, 1700.0)  # [deg] per episode
#: (round, (avoid, near, far) [m]) in the order tried.
CANDIDATES: tuple[tuple[int, tuple[float, float, float]], ...] = (
    (1, (0.9, 0.6, 1.0)),
    (1, (1.0, 0.6, 1.0)),
    (1, (0.8, 0.55, 1.05)),
    (1, (1.0, 0.65, 0.95)),
    (1, (1.2, 0.6, 1.0)),
    (2, (0.9, 0.6, 1.05)),
    (2, (0.9, 0.58, 1.0)),
    (2, (0.95, 0.6, 1.02)),
    (2, (0.85, 0.6, 1.0)),
    (2, (0.9, 0.62, 1.0)),
    (3, (0.8, 0.6, 1.0)),
    (3, (0.75, 0.6, 1.0)),
    (3, (0.85, 0.58, 1.0)),
    (3, (0.85, 0.6, 0.98)),
)


def measure(env_id: str, distances: tuple[float, float, float], episodes: int) -> dict[str, np.ndarray]:
    env = gym.make(env_id)
    base = env.unwrapped
    avoid, near, far = distances
    reflex = PaperReflex(
        continuous=base.continuous, avoid_distance=avoid, near_distance=near, far_distance=far
    )
    rows = [run_reflex_episode(env, seed=seed, reflex=reflex) for seed in range(episodes)]
    env.close()
    return {key: np.asarray([row[key] for row in rows], dtype=float) for key in rows[0]}


def score(failures: float, steer: float) -> float:
    relative_failures = (failures - PAPER["failures"]) / PAPER["failures"]
    return math.hypot(relative_failures, (steer - PAPER["steer"]) / PAPER["steer"])


def admissible(r: dict[str, np.ndarray]) -> bool:
    f, s = r["failures"].mean(), r["steer_deg"].mean()
    return (
        r["collisions"].sum() == 0
        and FAILURES_RANGE[0] <= f <= FAILURES_RANGE[1]
        and STEER_RANGE[0] <= s <= STEER_RANGE[1]
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    t0 = time.perf_counter()
    rows, results = [], []
    for k, (rnd, distances) in enumerate(CANDIDATES, start=1):
        r = measure("WallFollowing-v1", distances, args.episodes)
        results.append(r)
        f, s = r["failures"], r["steer_deg"]
        rows.append(
            f"| {k} | {rnd} | {distances[0]} / {distances[1]} / {distances[2]} "
            f"| {f.mean():.2f} ± {f.std(ddof=1):.2f} | {np.median(f):.0f} "
            f"| {s.mean():.0f} ± {s.std(ddof=1):.0f} "
            f"| {r['reward'].mean():.2f} | {int(r['collisions'].sum())} | {r['min_true_distance'].min():.3f} "
            f"| {'yes' if admissible(r) else 'no'} | {score(f.mean(), s.mean()):.3f} |"
        )
    ok = [k for k, r in enumerate(results) if admissible(r)]
    best = min(ok, key=lambda k: score(results[k]["failures"].mean(), results[k]["steer_deg"].mean()))
    chosen = CANDIDATES[best][1]
    checks = []
    for env_id in ("WallFollowing-v1", "WallFollowingFurnished-v1"):
        r = measure(env_id, chosen, args.episodes)
        checks.append(
            f"| {env_id} | {r['failures'].mean():.2f} ± {r['failures'].std(ddof=1):.2f} "
            f"| {r['steer_deg'].mean():.0f} ± {r['steer_deg'].std(ddof=1):.0f} | {r['reward'].mean():.2f} "
            f"| {int(r['collisions'].sum())} | {r['min_true_distance'].min():.3f} |"
        )
    status = (
        "matches the shipped default"
        if tuple(chosen) == tuple(PAPER_DISTANCES)
        else f"DIFFERS from the shipped default {PAPER_DISTANCES}"
    )
    lines = [
        '# Calibration of the "paper" reflex (`wallfollow.PaperReflex`)',
        "",
        f"Written by `python -m benchmarks.scripts.reflex_calibration --episodes {args.episodes}` "
        f"(wallfollow {wallfollow.__version__}, Python {platform.python_version()}, "
        f"{time.perf_counter() - t0:.0f} s). Room (`WallFollowing-v1`, grid sensing), seeds "
        f"0..{args.episodes - 1}, 250 steps per episode, actions from the candidate reflex only; mean ± "
        "standard deviation over episodes. The rules, the candidates' order and the rule of choice are in "
        "the script's docstring; no learner had been measured on this reflex when it was chosen.",
        "",
        "| # | round | avoid / near / far [m] | failures / episode | median | steer [deg] / episode "
        "| reward / episode | collisions | closest approach [m] | admissible | distance to paper |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        f"| paper | | | {PAPER['failures']:.0f} | | {PAPER['steer']:.0f} | -11.5 | 0 | | | |",
        "",
        f"**Chosen: #{best + 1}, avoid / near / far = {chosen[0]} / {chosen[1]} / {chosen[2]} m** "
        f"({status}). Admissible: no collision, {FAILURES_RANGE[0]:.0f}-{FAILURES_RANGE[1]:.0f} failures and "
        f"{STEER_RANGE[0]:.0f}-{STEER_RANGE[1]:.0f}° per episode.",
        "",
        "The chosen reflex in both rooms (the same seeds):",
        "",
        "| env | failures / episode | steer [deg] / episode | reward / episode | collisions "
        "| closest approach [m] |",
        "|---|---|---|---|---|---|",
        *checks,
        "",
        "The paper's reward (-11.5) is not a target: with 5 actions, 7 failures and 1,220° it cannot hold "
        "(issue 10). Closest approach: the smallest true distance from the robot's centre to any wall (the "
        "body radius is 0.25 m).",
    ]
    text = "\n".join(lines) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
