"""Where the tuned entry's deployed steering comes from, and what its turns are worth (issue 20, round 29).

    python -m benchmarks.scripts.steering_sources [--seeds 1000-1004] [--workers 2] [--round 29]

A measurement, no choice. For each room, the shipped ``-conf tuned`` entry learns 10,000 steps on each
training seed (as ``benchmarks.scripts.regime.run_one`` does), then its 10 evaluation episodes
(``seed * 100 + 500000 + k``) are driven:

- by the stock loop ``model.predict(obs, deterministic=True)``, each step classified by the column the
  learner chose (R, the reflex's column, or a fixed action a_l), whether the nearest unit was made at a
  failure state, whether the executed action is straight (|a| <= 5°, the only steps that earn the lane
  reward) and whether the reflex would go straight in the same situation;
- by four counterfactual policies on the same episodes: the learner, except that the reflex's action is
  taken wherever the reflex goes straight ("the reflex where it goes straight"), and the learner with its
  turns of 5° < |a| <= 20° (the ±15° actions and their blends) replaced by the same sign times 5°, 7.5° or
  10°; and the reflex alone. The env's recovery gives the reflexes the step after a failure in each.

Written to ``benchmarks/results/learner/steering-<round>.md`` (``--round``, 29 by default: the entry round
29 measured, search #70; ``--round 34`` measured the entry round 34 shipped, search #70 with κ = 0); means
over the seeds of the per-episode figures.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from collections import Counter
from typing import Any

import numpy as np

from benchmarks.paths import ROOT
from benchmarks.scripts.learner_rounds import BASELINE
from benchmarks.scripts.learner_tables import STEPS
from benchmarks.scripts.regime import CRITERIA, EVAL_SEED_OFFSET, EVAL_SEEDS, evaluate

ROOMS = ("WallFollowing-v1", "WallFollowingFurnished-v1")
OUT = ROOT / "benchmarks" / "results" / "learner"
STRAIGHT = 5.0 / 30.0  # |a| <= 5° in the env's action units (the steering angle over 30°)
TURN = 20.0 / 30.0  # the turns replaced by the softened policies: 5° < |a| <= 20°
POLICIES = (
    "learner",
    "the reflex where it goes straight",
    "turns as 5°",
    "turns as 7.5°",
    "turns as 10°",
    "reflex",
)


def _learnt(env_id: str, seed: int) -> tuple[Any, Any]:
    import gymnasium as gym
    import wallfollow  # noqa: F401

    from benchmarks.scripts.learner_options import _kwargs
    from sb3_cq import ContinuousActionQ

    model = ContinuousActionQ("ITPMPolicy", gym.make(env_id), seed=seed, **_kwargs(BASELINE, env_id))
    made: dict[int, bool] = {}  # unit -> made at a failure state (the learner's _perceive makes every unit)
    perceive = model.policy.learner._perceive

    def recording(x: np.ndarray, failure: bool, x_env: np.ndarray) -> Any:
        seen = perceive(x, failure, x_env)
        if seen.new_unit >= 0:
            made[seen.new_unit] = bool(failure)
        return seen

    model.policy.learner._perceive = recording
    model.learn(STEPS)
    return model, made


def _column(learner: Any, obs: np.ndarray) -> tuple[str, int]:
    # the column the greedy selection takes at obs ("R", "a_l=±N°", or "outside" every field) and the unit
    xs = learner._map_input(obs[None].astype(np.float64))
    idx, _ = learner.itpm.nearest_batch(xs)
    unit = int(idx[0])
    _, best, inside = learner.greedy_actions(obs[None].astype(np.float64))
    if not inside[0]:
        return "outside every field (the reflex)", unit
    row = None
    if learner._predict_blend is not None:
        row = learner._smoothed_row(unit, -1, xs[0], learner._predict_blend)
    chosen = learner._select_with_reflex(unit, obs, explore=False, q=row)
    if chosen.reflex_choice >= 0:
        return "R", unit
    return f"a_l = {30.0 * float(learner.actions[int(best[0])]):+.0f}°", unit


def _job(job: tuple[str, int]) -> dict[str, Any]:
    env_id, seed = job
    import gymnasium as gym

    model, made = _learnt(env_id, seed)
    learner = model.policy.learner
    env = gym.make(env_id)
    reflex = env.unwrapped.reflex
    seeds = [seed * 100 + EVAL_SEED_OFFSET + k for k in range(EVAL_SEEDS)]
    kinds: Counter[tuple[str, str, str, str]] = Counter()

    def classified(obs: np.ndarray) -> np.ndarray:
        action = model.predict(obs, deterministic=True)[0]
        column, unit = _column(learner, obs)
        reflex_action = float(np.asarray(reflex(obs)).reshape(-1)[0])
        kinds[
            (
                column,
                "made at a failure" if made.get(unit, False) else "made outside every field",
                "straight" if abs(float(action[0])) <= STRAIGHT + 1e-9 else "turns",
                "straight" if abs(reflex_action) <= STRAIGHT + 1e-9 else "turns",
            )
        ] += 1
        return action

    def where_straight(obs: np.ndarray) -> np.ndarray:
        by_reflex = np.asarray(reflex(obs), dtype=np.float32).reshape(1)
        return (
            by_reflex
            if abs(float(by_reflex[0])) <= STRAIGHT + 1e-9
            else model.predict(obs, deterministic=True)[0]
        )

    def softened(degrees: float) -> Any:
        def act(obs: np.ndarray) -> np.ndarray:
            action = model.predict(obs, deterministic=True)[0]
            if STRAIGHT + 1e-9 < abs(float(action[0])) <= TURN:
                return (np.sign(action) * degrees / 30.0).astype(np.float32)
            return action

        return act

    predicts = [classified, where_straight, softened(5.0), softened(7.5), softened(10.0), None]
    rows = {name: evaluate(act, env_id, seeds) for name, act in zip(POLICIES, predicts, strict=True)}
    return {
        "env": env_id,
        "seed": seed,
        "policies": {
            name: {k: float(np.mean([e[k] for e in rows[name]])) for k in CRITERIA} for name in rows
        },
        "kinds": {" | ".join(key): count for key, count in kinds.items()},
        "units": int(learner.itpm.n_units),
    }


def report(results: list[dict[str, Any]], command: str, seconds: float, number: int = 29) -> str:
    seeds = sorted({r["seed"] for r in results})
    lines = [
        f"# Where the tuned entry's deployed steering comes from (round {number}'s diagnosis)",
        "",
        f"Written by `{command}` ({seconds:.0f} s): the shipped `-conf tuned` entry,"
        f" {STEPS:,} learning steps on each of the seeds {seeds[0]}-{seeds[-1]}, then"
        f" {EVAL_SEEDS} evaluation episodes a seed; means over the seeds."
        " The protocol is the script's docstring.",
    ]
    for env_id in ROOMS:
        mine = [r for r in results if r["env"] == env_id]
        if not mine:
            continue
        lines += ["", f"## {env_id}", "", "| policy | reward | failures | steering [deg] | collisions |"]
        lines += ["|---|---|---|---|---|"]
        for name in POLICIES:
            means = {k: np.mean([r["policies"][name][k] for r in mine]) for k in CRITERIA}
            lines.append(
                f"| {name} | {means['reward']:.2f} | {means['failures']:.2f} | {means['steer']:,.0f}"
                f" | {means['collisions']:.2f} |"
            )
        kinds: Counter[str] = Counter()
        for r in mine:
            kinds.update(r["kinds"])
        total = sum(kinds.values())
        lines += [
            "",
            "The learner's evaluation steps, by the column chosen, the nearest unit, and whether the executed"
            " action and the reflex's action in the same situation are straight (|a| <= 5°); every kind of at"
            " least 0.5% of the steps:",
            "",
            "| column | nearest unit | executed | the reflex | share of steps |",
            "|---|---|---|---|---|",
        ]
        for key, count in kinds.most_common():
            if count / total >= 0.005:
                lines.append(f"| {key} | {count / total:.1%} |")
        lines.append(f"\nUnits after learning: {np.mean([r['units'] for r in mine]):.1f} on average.")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    import sys

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1000-1004", help="first-last training seeds")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--round", type=int, default=29, help="the round whose entry is measured (the file)")
    command = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(command)
    first, last = (int(s) for s in args.seeds.split("-"))
    jobs = [(env_id, seed) for env_id in ROOMS for seed in range(first, last + 1)]
    t0 = time.perf_counter()
    if args.workers <= 1:
        results = [_job(job) for job in jobs]
    else:
        with mp.get_context("spawn").Pool(args.workers) as pool:
            results = pool.map(_job, jobs)
    text = report(
        results,
        " ".join(["python -m benchmarks.scripts.steering_sources", *command]),
        time.perf_counter() - t0,
        args.round,
    )
    (OUT / f"steering-{args.round}.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
