"""Round 22 of issue 20's search: the map's hyperparameters searched again, with the reflex's column on.

    python -m benchmarks.scripts.learner_search [--trials 80] [--workers 2]
    python -m benchmarks.scripts.learner_options confirm --round 22 --choice "search #N" [--env ID]

Protocol, fixed before it ran (this script's commit precedes its reports). Rounds 14-21 added the reflex's
column R (``reflex_as_action``) and its options to the shipped ``-conf tuned`` entry, whose eight paper
hyperparameters were tuned by RL Zoo's optimizer *without* R (``benchmarks/results/tuning/report.md``).
With R a unit's values, its field and its learning rate do a different job (a unit follows the reflex
until R loses its lead μ), and every round changed one or two of the options with those eight held where
the paper's learner wanted them. Round 22 searches them together, for the task (both rooms), on the
training seeds only:

- Space: the zoo sampler's eight hyperparameters in its own ranges (``sb3_cq.zoo.sample_caq_params``:
  k_r, k_q, δ, δ_r / δ, λ, 1 − γ, α, f; β0 is drawn and unused, the variant being the tuned entry's
  continuous discounted one), with ``reflex_as_action=True`` and three options: ``reflex_action_lead`` μ
  log-uniform in [0.05, 3] (round 15's grid spans 0.3-3), ``neighbor_smoothing`` ς in {0, 0.25, 0.5}
  (round 5's grid below 1) and ``reflex_yields_at_failures`` in {False, True}. Everything else is the tuned
  entry's.
- Sampler: Optuna's TPE, seed 22, ``--trials`` 80 trials; the first trial is the tuned entry's eight values
  with ς = 0.5, μ = 0.3 and no yield (rounds 17-18's combination), so the search starts from the best
  held-out room reward measured so far.
- Each trial: 10,000 learning steps and 10 evaluation episodes (``benchmarks.scripts.regime.run_one``, as
  every round) on each of the training seeds 1000-1004 in both rooms (WallFollowing-v1 and
  WallFollowingFurnished-v1). Objective (maximised): the smaller of the two rooms' gains in mean
  evaluation reward over the tuned entry's on the same seeds and room (measured first, by this script), so
  a trial must gain in both rooms (tune_caq's smaller-of-the-two rule, against the tuned entry).
- Choice: the trial with the highest objective among those whose mean failures while learning are at most
  the tuned entry's in each room and that collide nowhere (round 9's conditions); if none qualifies, or its
  objective is not above 0, nothing is confirmed. It is named ``search #N`` (N the trial's number).
- Confirmation: ``learner_options confirm --round 22 --choice "search #N"`` on 30 held-out seeds never used
  before (2340-2369) in both rooms, against the tuned entry, with round 21's paired test against the
  reflex; shipped in ``-conf tuned`` under round 8's rule (confirmed in the room; in the furnished room
  failures while learning and evaluation failures not higher, no collision).

Writes ``benchmarks/results/learner/search-22.json`` (every trial: its parameters, its settings and its
per-room means; the tuned entry's means; the choice), read by ``benchmarks.scripts.learner_rounds`` for
round 22's settings, and ``search-22.md`` (the best trials and the choice).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import time
from typing import Any

import numpy as np

from benchmarks.scripts.learner_options import OUT, SCREEN_SEEDS, STEPS, _kwargs
from benchmarks.scripts.learner_rounds import BASELINE, SEARCH_22
from benchmarks.scripts.learner_tables import collision_count
from benchmarks.scripts.regime import run_one

ROOMS = ("WallFollowing-v1", "WallFollowingFurnished-v1")
TRIALS = 80
SAMPLER_SEED = 22
REPORT = OUT / "search-22.md"
#: the first trial: the tuned entry's eight values (in the sampler's terms) with rounds 17-18's options
START = {
    "receptive_field": 0.306704,
    "initial_q": 4.333092,
    "nearest_lr": 0.000284,
    "neighbor_ratio": 1.6e-05 / 0.000284,
    "trace_decay": 0.939531,
    "one_minus_gamma": 1.0 - 0.98235,
    "learning_rate": 0.102754,
    "average_reward_lr": 0.1,
    "other_q_fraction": 0.150991,
    "reflex_action_lead": 0.3,
    "neighbor_smoothing": 0.5,
    "reflex_yields_at_failures": False,
}


def settings(trial: Any) -> dict[str, Any]:
    """A trial's ContinuousActionQ arguments that differ from the tuned entry (the protocol's space)."""
    from sb3_cq.zoo import sample_caq_params

    changes = sample_caq_params(trial, 1, 1, {})
    changes.pop("average_reward_lr")  # drawn by the zoo's sampler; unused by the discounted variant
    changes["reflex_as_action"] = True
    changes["reflex_action_lead"] = trial.suggest_float("reflex_action_lead", 0.05, 3.0, log=True)
    changes["neighbor_smoothing"] = trial.suggest_categorical("neighbor_smoothing", [0.0, 0.25, 0.5])
    yields = trial.suggest_categorical("reflex_yields_at_failures", [False, True])
    changes["reflex_yields_at_failures"] = yields
    return changes


def _job(job: tuple[dict[str, Any], str, int]) -> dict[str, Any]:
    changes, env_id, seed = job
    return run_one(("trial", {**_kwargs(BASELINE, env_id), **changes}, env_id, seed, STEPS))


def room_means(results: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Per room: the mean evaluation reward, failures and steering, failures while learning, collisions."""
    out = {}
    for env_id in ROOMS:
        rows = [r for r in results if r["env"] == env_id]
        out[env_id] = {
            "reward": float(np.mean([r["eval"]["reward"] for r in rows])),
            "failures": float(np.mean([r["eval"]["failures"] for r in rows])),
            "steer": float(np.mean([r["eval"]["steer"] for r in rows])),
            "learn_failures": float(np.mean([r["learn_failures_total"] for r in rows])),
            "collisions": collision_count(rows),  # learning and evaluation, counted
        }
    return out


def measure(changes: dict[str, Any], pool: Any) -> dict[str, dict[str, float]]:
    jobs = [(changes, env_id, seed) for env_id in ROOMS for seed in SCREEN_SEEDS]
    results = pool.map(_job, jobs) if pool is not None else [_job(job) for job in jobs]
    for job, result in zip(jobs, results, strict=True):
        result["env"] = job[1]
    return room_means(results)


def objective(means: dict[str, dict[str, float]], tuned: dict[str, dict[str, float]]) -> float:
    """The smaller of the two rooms' gains in mean evaluation reward over the tuned entry's."""
    return min(means[env_id]["reward"] - tuned[env_id]["reward"] for env_id in ROOMS)


def admissible(means: dict[str, dict[str, float]], tuned: dict[str, dict[str, float]]) -> bool:
    """Round 9's conditions: failures while learning at most the tuned entry's in each room, no collision."""
    return all(
        means[room]["learn_failures"] <= tuned[room]["learn_failures"] and means[room]["collisions"] == 0
        for room in ROOMS
    )


def choose(trials: list[dict[str, Any]]) -> int | None:
    """The protocol's choice: the admissible trial with the highest objective, if that is above 0."""
    fits = [t for t in trials if t["admissible"]]
    best = max(fits, key=lambda t: t["objective"], default=None)
    return None if best is None or best["objective"] <= 0.0 else int(best["number"])


def report(data: dict[str, Any], seconds: float, command: str) -> list[str]:
    tuned, trials = data["tuned"], data["trials"]
    lines = [
        "# Learner search, round 22: the map's hyperparameters with the reflex's column",
        "",
        f"Written by `python -m benchmarks.scripts.learner_search {command}` ({seconds:.0f} s):"
        f" {len(trials)} trials of Optuna's TPE (seed {SAMPLER_SEED}), each 10,000 learning steps and 10"
        f" evaluation episodes on the training seeds {SCREEN_SEEDS.start}-{SCREEN_SEEDS.stop - 1} in both"
        " rooms; means over the seeds. The protocol is the script's docstring.",
        "",
        "| trial | ς | μ | yields | k_r | k_q | α | λ | γ | f | δ | room reward | furnished reward"
        " | failures while learning (room, furnished) | collisions | objective | admissible |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    room, furnished = ROOMS
    lines.append(
        f"| tuned entry | 0 | | | 0.3067 | 4.333 | 0.1028 | 0.940 | 0.9824 | 0.151 | 0.000284"
        f" | {tuned[room]['reward']:.2f} | {tuned[furnished]['reward']:.2f}"
        f" | {tuned[room]['learn_failures']:.1f}, {tuned[furnished]['learn_failures']:.1f}"
        f" | {tuned[room]['collisions'] + tuned[furnished]['collisions']:.0f} | | |"
    )
    for t in sorted(trials, key=lambda t: -t["objective"])[:15]:
        c, m = t["changes"], t["means"]
        lines.append(
            f"| {t['number']} | {c['neighbor_smoothing']:g} | {c['reflex_action_lead']:.3g}"
            f" | {'yes' if c['reflex_yields_at_failures'] else 'no'} | {c['receptive_field']:.4g}"
            f" | {c['initial_q']:.4g} | {c['learning_rate']:.4g} | {c['trace_decay']:.3f} | {c['gamma']:.4f}"
            f" | {c['other_q_fraction']:.3f} | {c['nearest_lr']:.3g} | {m[room]['reward']:.2f}"
            f" | {m[furnished]['reward']:.2f} | {m[room]['learn_failures']:.1f},"
            f" {m[furnished]['learn_failures']:.1f}"
            f" | {m[room]['collisions'] + m[furnished]['collisions']:.0f}"
            f" | {t['objective']:+.2f} | {'yes' if t['admissible'] else 'no'} |"
        )
    admitted = sum(t["admissible"] for t in trials)
    choice = data["choice"]
    lines += [
        "",
        f"{admitted} of {len(trials)} trials meet round 9's conditions. The 15 trials with the highest"
        " objective are listed.",
        "",
        "Choice by the protocol's rule: "
        + (f"**search #{choice}**." if choice is not None else "**none** (nothing to confirm)."),
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    import optuna

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=TRIALS)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    command = " ".join(f"--{k} {v}" for k, v in vars(args).items())
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    t0 = time.perf_counter()
    pool = mp.get_context("spawn").Pool(args.workers) if args.workers > 1 else None
    try:
        tuned = measure({}, pool)
        sampler = optuna.samplers.TPESampler(seed=SAMPLER_SEED)
        study = optuna.create_study(direction="maximize", sampler=sampler)
        study.enqueue_trial(START)
        trials = []
        for _ in range(args.trials):
            trial = study.ask()
            changes = settings(trial)
            means = measure(changes, pool)
            value = objective(means, tuned)
            study.tell(trial, value)
            trials.append(
                {
                    "number": trial.number,
                    "params": trial.params,
                    "changes": changes,
                    "means": means,
                    "objective": value,
                    "admissible": admissible(means, tuned),
                }
            )
            print(f"trial {trial.number}: objective {value:+.2f}, admissible {trials[-1]['admissible']}")
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    data = {"tuned": tuned, "trials": trials, "choice": choose(trials)}
    SEARCH_22.write_text(json.dumps(data, indent=1) + "\n")
    REPORT.write_text("\n".join(report(data, time.perf_counter() - t0, command)) + "\n")
    print(REPORT.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
