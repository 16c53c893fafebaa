"""Why Table 1's receptive field does not carry over to our world: a k_r sweep, and the lane in input space.

The paper (section 4) tuned Table 1 "in an initial exploratory phase" on its own simulator. In ours the
learner with k_r = 0.2 does not beat the reflex it starts from (benchmarks/scripts/learning_check.py,
benchmarks/results/paper/). This script measures two things that explain it, without changing the
world or the paper's settings anywhere else:

1. **How wide the lane is in input space.** The robot is placed beside the west wall of the room,
   heading along it, at distances r from 0.55 m to 1.05 m (ideal sensing, so that the numbers are
   geometry, not sensor noise), and the Euclidean distance between the observation at r and the one
   at the lane's centre (0.8 m) is printed. A unit's receptive field (radius k_r, note 1) covers every
   situation closer than k_r to its centre: where the whole lane lies inside k_r, one unit, and so one
   action, serves both edges of the lane.
2. **A sweep of k_r** (everything else Table 1, continuous-action discounted CAQ, WallFollowing-v1,
   10,000 steps = 40 episodes, ``--seeds`` runs per value, through the same run code as the suites,
   :func:`benchmarks.runner.execution.execute_run`): failures, reward and steer per episode over the first and
   last 5 training episodes, the units created, and the *reflex agreement* of the final map: the share
   of steps of its deterministic evaluation episodes where the map's action, rounded to the nearest of
   the M = 5 actions, is the action the reflex would take in the same situation.

This is a diagnosis, not a tuning: the paper's value stays the default everywhere, and the suites
report the paper's settings.

Usage::

    python -m benchmarks.scripts.sensitivity [--seeds 5] [--steps 10000] [--workers 2] [--out DIR]

It writes ``DIR/report.md`` (default ``benchmarks/results/sensitivity/``) and prints it.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.paths import RESULTS
from benchmarks.runner.execution import execute_run
from benchmarks.runner.recorder import EpisodeRecorder, episode_metrics_callback
from benchmarks.runner.specs import Phase, RunSpec, eval_seeds

ENV_ID = "WallFollowing-v1"
TABLE1_RECEPTIVE_FIELD = 0.2  # k_r, Table 1
RECEPTIVE_FIELDS = (0.05, 0.1, 0.2, 0.4)
LANE_CENTRE = 0.8  # [m] halfway between r− = 0.5 m and r+ = 1.1 m
DEFAULT_OUT = RESULTS / "sensitivity"


def lane_in_input_space(distances: tuple[float, ...] = (0.55, 0.65, 0.8, 0.95, 1.05)) -> list[tuple]:
    """(r [m], r of the nearest sector as sensed [m], distance in input space to the lane centre's
    observation) for the robot beside the room's west wall (x = 0), heading north along it."""
    import gymnasium as gym
    import wallfollow  # noqa: F401  (registers the ids)

    env = gym.make(ENV_ID, sensing="ideal")
    observations = {}
    for r in (*distances, LANE_CENTRE):
        obs, _ = env.reset(seed=0, options={"pose": (r, 3.0, math.pi / 2)})
        observations[r] = obs.astype(np.float64)
    env.close()
    centre = observations[LANE_CENTRE]
    return [
        (r, float(1.0 / observations[r].max() - 1.0), float(np.linalg.norm(observations[r] - centre)))
        for r in distances
    ]


def reflex_agreement(model: Any, seeds: list[int]) -> float:
    """Share of steps, over one deterministic episode per seed, where the map's action (rounded to the
    nearest discrete action) equals the reflex's action in the same situation."""
    import gymnasium as gym

    env = gym.make(ENV_ID)
    reflex = env.unwrapped.reflex
    actions = np.linspace(-1.0, 1.0, 5)
    same = total = 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            ours = int(np.argmin(np.abs(actions - float(np.asarray(action).ravel()[0]))))
            theirs = int(np.argmin(np.abs(actions - float(np.asarray(reflex(obs)).ravel()[0]))))
            same += ours == theirs
            total += 1
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
    env.close()
    return same / total


def run_with_agreement(spec: RunSpec) -> dict[str, Any]:
    """One sweep run: learn with the suites' per-episode recorder, then measure the reflex agreement
    of the final map on the run's evaluation seeds (:func:`benchmarks.runner.specs.eval_seeds`)."""
    import gymnasium as gym
    import wallfollow  # noqa: F401

    from sb3_cq import ContinuousActionQ

    phase = spec.phases[0]
    recorder = EpisodeRecorder(1, phase.name)
    model = ContinuousActionQ("ITPMPolicy", gym.make(phase.env_id), seed=spec.seed, **spec.kwargs())
    recorder.n_units = lambda: model.policy.itpm.n_units
    model.learn(phase.steps, callback=episode_metrics_callback()(recorder, phase, 0, 0))
    summary = {
        "group": spec.group,
        "seed": spec.seed,
        "n_units": float(model.policy.itpm.n_units),
        "reflex_agreement": reflex_agreement(model, eval_seeds(spec)),
    }
    return {"summary": summary, "episodes": recorder.episodes}


def sweep_specs(seeds: int, steps: int) -> list[RunSpec]:
    specs = [
        RunSpec(
            algo="caq",
            group=f"kr{kr:g}",
            seed=seed,
            phases=(Phase(ENV_ID, steps, name="room"),),
            hyperparams=(("receptive_field", kr),),
            eval_episodes=5,
            hyperparams_source="Table 1 but receptive_field",
        )
        for kr in RECEPTIVE_FIELDS
        for seed in range(seeds)
    ]
    specs += [
        RunSpec(
            algo="reflex",
            group="reflex",
            seed=seed,
            phases=(Phase(ENV_ID, steps, name="room"),),
            eval_episodes=5,
        )
        for seed in range(seeds)
    ]
    return specs


def _mean_ci(values: list[float], digits: int = 2) -> str:
    a = np.asarray(values, dtype=float)
    if len(a) < 2:
        return f"{a.mean():.{digits}f}"
    half = 1.96 * a.std(ddof=1) / math.sqrt(len(a))
    return f"{a.mean():.{digits}f} ± {half:.{digits}f}"


def report(results: list[dict[str, Any]], lane: list[tuple], args: argparse.Namespace, seconds: float) -> str:
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        groups.setdefault(r["summary"]["group"], []).append(r)
    lines = [
        "# Receptive-field sensitivity (a diagnosis of the paper's k_r in our world)",
        "",
        f"Written by `python -m benchmarks.scripts.sensitivity --seeds {args.seeds} --steps {args.steps}` in "
        f"{seconds:.0f} s on {platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}.",
        f"Continuous-action discounted CAQ on {ENV_ID}, Table 1 except k_r; seeds 0..{args.seeds - 1}; "
        "mean ± 95% normal interval over seeds of the per-episode means.",
        "",
        "## The lane in input space",
        "",
        "Robot beside the west wall, heading along it, ideal sensing. Distance in input space between the "
        f"observation at r and the one at the lane centre ({LANE_CENTRE} m); Table 1's k_r = "
        f"{TABLE1_RECEPTIVE_FIELD}.",
        "",
        "| r [m] | sensed nearest distance [m] | ‖x(r) − x(0.8 m)‖ | inside k_r = 0.2 of the centre |",
        "|---|---|---|---|",
    ]
    for r, sensed, dist in lane:
        inside = "yes" if dist <= TABLE1_RECEPTIVE_FIELD else "no"
        lines.append(f"| {r:.2f} | {sensed:.3f} | {dist:.3f} | {inside} |")
    lines += [
        "",
        "## Sweep",
        "",
        "| k_r | failures first 5 | failures last 5 | reward last 5 | steer last 5 [deg] | units | "
        "reflex agreement |",
        "|---|---|---|---|---|---|---|",
    ]
    order = [f"kr{kr:g}" for kr in RECEPTIVE_FIELDS] + ["reflex"]
    for name in order:
        runs = groups.get(name, [])
        if not runs:
            continue

        def per_run(key: str, which: slice, runs=runs) -> list[float]:
            return [float(np.mean([e[key] for e in r["episodes"]][which])) for r in runs]

        first, last = slice(0, 5), slice(-5, None)
        label = "reflex only" if name == "reflex" else name[2:] + (" (Table 1)" if name == "kr0.2" else "")
        units = "" if name == "reflex" else _mean_ci([r["summary"]["n_units"] for r in runs], 0)
        agree = "" if name == "reflex" else _mean_ci([r["summary"]["reflex_agreement"] for r in runs])
        lines.append(
            f"| {label} | {_mean_ci(per_run('failures', first))} | {_mean_ci(per_run('failures', last))} | "
            f"{_mean_ci(per_run('reward', last))} | {_mean_ci(per_run('steer', last), 0)} | "
            f"{units} | {agree} |"
        )
    lines.append("")
    return "\n".join(lines)


def _run(spec: RunSpec) -> dict[str, Any]:
    return execute_run(spec) if spec.algo == "reflex" else run_with_agreement(spec)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.scripts.sensitivity", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.steps < 1_250:
        parser.error("--seeds must be >= 1 and --steps >= 1250 (5 episodes of 250 steps)")
    t0 = time.perf_counter()
    lane = lane_in_input_space()
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=args.workers, mp_context=ctx) as pool:
        results = list(pool.map(_run, sweep_specs(args.seeds, args.steps)))
    text = report(results, lane, args, time.perf_counter() - t0)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "report.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
