"""Round 22 of issue 20's search: the map's hyperparameters searched again, with the reflex's column on.

    python -m benchmarks.scripts.learner_search [--round 22] [--trials 80] [--workers 2]
    python -m benchmarks.scripts.learner_search --round 27 [--trials 60] [--workers 2]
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

Round 27 (``--round 27``), fixed before it ran (this docstring's commit precedes its reports), after round
26 shipped search #70: its room reward averages 14.04 over 150 held-out seeds, just under issue 20's 14.26,
and it steers more than the reflex (about 1,900 degrees an episode against 1,585). The same search again,
from the new tuned entry (search #70 is now ``-conf tuned``, so every gain is over it), with three
changes: the training seeds 1000-1009 (ten, not five: the furnished room's 5-seed standard error, about
3.3, was as large as the losses round 22 saw there), the section-3.2 blend's scale κ (``blend_scale``,
uniform in [0, 1], round 1's range) added to the space (the blend of the fixed actions is where a
continuous step steers in between them), and 60 trials (about 15 s each), the first being search #70
itself (κ = 1; its objective is 0 by construction). Sampler seed 27. The same objective, conditions and rule
of choice (an objective above 0 is a reward gain over search #70 in both rooms); the choice, ``search
27 #N``, is confirmed on 60 held-out seeds never used before (2550-2609) in both rooms (``learner_options
confirm --round 28 --choice "search 27 #N" [--env WallFollowingFurnished-v1]``) and ships in ``-conf
tuned`` under round 26's rule (confirmed in the room; in the furnished room failures while learning and
evaluation failures not higher, runs with a collision no more than the tuned entry's).

Writes ``benchmarks/results/learner/search-22.json`` (every trial: its parameters, its settings and its
per-room means; the tuned entry's means; the choice), read by ``benchmarks.scripts.learner_rounds`` for
round 22's settings, and ``search-22.md`` (the best trials and the choice); round 27 the same as
``search-27.json`` and ``search-27.md``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import time
from typing import Any, NamedTuple

import numpy as np

from benchmarks.scripts.learner_options import OUT, SCREEN_SEEDS, STEPS, _kwargs
from benchmarks.scripts.learner_rounds import BASELINE, search_file
from benchmarks.scripts.learner_tables import collision_count
from benchmarks.scripts.regime import run_one

ROOMS = ("WallFollowing-v1", "WallFollowingFurnished-v1")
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
#: round 27's first trial: search #70 (the tuned entry since round 26) in the sampler's terms, κ = 1
START_27 = {
    "receptive_field": 0.46733132286080875,
    "initial_q": 4.301735790573616,
    "nearest_lr": 0.0005191087388873813,
    "neighbor_ratio": 1.2047756508207469e-05 / 0.0005191087388873813,
    "trace_decay": 0.8377772005349851,
    "one_minus_gamma": 1.0 - 0.990555795895276,
    "learning_rate": 0.3936169478823685,
    "average_reward_lr": 0.1,
    "other_q_fraction": 0.044386079495265074,
    "reflex_action_lead": 0.9948897337942525,
    "neighbor_smoothing": 0.25,
    "reflex_yields_at_failures": True,
    "blend_scale": 1.0,
}


class Search(NamedTuple):
    """One round's search (the module docstring)."""

    trials: int
    seeds: range  # the training seeds of each trial, in both rooms
    sampler_seed: int
    start: dict[str, Any]  # the first trial, in the sampler's terms
    blend_scale: bool  # κ in the space


SEARCHES = {
    22: Search(80, SCREEN_SEEDS, 22, START, False),
    27: Search(60, range(1000, 1010), 27, START_27, True),
}


def settings(trial: Any, blend_scale: bool = False) -> dict[str, Any]:
    """A trial's ContinuousActionQ arguments that differ from the tuned entry (the protocol's space; κ too
    with ``blend_scale``, round 27)."""
    from sb3_cq.zoo import sample_caq_params

    changes = sample_caq_params(trial, 1, 1, {})
    changes.pop("average_reward_lr")  # drawn by the zoo's sampler; unused by the discounted variant
    changes["reflex_as_action"] = True
    changes["reflex_action_lead"] = trial.suggest_float("reflex_action_lead", 0.05, 3.0, log=True)
    changes["neighbor_smoothing"] = trial.suggest_categorical("neighbor_smoothing", [0.0, 0.25, 0.5])
    yields = trial.suggest_categorical("reflex_yields_at_failures", [False, True])
    changes["reflex_yields_at_failures"] = yields
    if blend_scale:
        changes["blend_scale"] = trial.suggest_float("blend_scale", 0.0, 1.0)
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


def measure(changes: dict[str, Any], pool: Any, seeds: range = SCREEN_SEEDS) -> dict[str, dict[str, float]]:
    jobs = [(changes, env_id, seed) for env_id in ROOMS for seed in seeds]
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


def _row(label: str, c: dict[str, Any], m: dict[str, dict[str, float]], tail: str) -> str:
    # one line of the report's table: a setting (the tuned entry's arguments, or a trial's) and its means
    room, furnished = ROOMS
    yields = "yes" if c.get("reflex_yields_at_failures") else "no"
    return (
        f"| {label} | {c.get('neighbor_smoothing', 0.0):g} | {c.get('reflex_action_lead') or 0.0:.3g}"
        f" | {yields} | {c.get('blend_scale', 1.0):.3g} | {c['receptive_field']:.4g} | {c['initial_q']:.4g}"
        f" | {c['learning_rate']:.4g} | {c['trace_decay']:.3f} | {c['gamma']:.4f}"
        f" | {c['other_q_fraction']:.3f}"
        f" | {c['nearest_lr']:.3g} | {m[room]['reward']:.2f} | {m[furnished]['reward']:.2f}"
        f" | {m[room]['learn_failures']:.1f}, {m[furnished]['learn_failures']:.1f}"
        f" | {m[room]['collisions'] + m[furnished]['collisions']:.0f} | {tail} |"
    )


def report(data: dict[str, Any], seconds: float, command: str, number: int = 22) -> list[str]:
    tuned, trials, search = data["tuned"], data["trials"], SEARCHES[number]
    lines = [
        f"# Learner search, round {number}: the map's hyperparameters with the reflex's column",
        "",
        f"Written by `python -m benchmarks.scripts.learner_search {command}` ({seconds:.0f} s):"
        f" {len(trials)} trials of Optuna's TPE (seed {search.sampler_seed}), each 10,000 learning steps and"
        f" 10 evaluation episodes on the training seeds {search.seeds.start}-{search.seeds.stop - 1} in both"
        " rooms; means over the seeds. The protocol is the script's docstring.",
        "",
        "| trial | ς | μ | yields | κ | k_r | k_q | α | λ | γ | f | δ | room reward | furnished reward"
        " | failures while learning (room, furnished) | collisions | objective | admissible |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        _row("tuned entry", data["tuned_settings"], tuned, " | "),
    ]
    for t in sorted(trials, key=lambda t: -t["objective"])[:15]:
        tail = f"{t['objective']:+.2f} | {'yes' if t['admissible'] else 'no'}"
        lines.append(_row(str(t["number"]), t["changes"], t["means"], tail))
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
    parser.add_argument("--round", type=int, choices=sorted(SEARCHES), default=22)
    parser.add_argument("--trials", type=int, default=None, help="the round's own number by default")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    search = SEARCHES[args.round]
    args.trials = search.trials if args.trials is None else args.trials
    command = " ".join(f"--{k} {v}" for k, v in vars(args).items())
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    t0 = time.perf_counter()
    pool = mp.get_context("spawn").Pool(args.workers) if args.workers > 1 else None
    try:
        tuned = measure({}, pool, search.seeds)
        sampler = optuna.samplers.TPESampler(seed=search.sampler_seed)
        study = optuna.create_study(direction="maximize", sampler=sampler)
        study.enqueue_trial(search.start)
        trials = []
        for _ in range(args.trials):
            trial = study.ask()
            changes = settings(trial, search.blend_scale)
            means = measure(changes, pool, search.seeds)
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
    entry = {k: v for k, v in _kwargs(BASELINE).items() if not callable(v)}  # the tuned entry it started from
    data = {"tuned": tuned, "tuned_settings": entry, "trials": trials, "choice": choose(trials)}
    search_file(args.round).write_text(json.dumps(data, indent=1, default=str) + "\n")
    report_path = OUT / f"search-{args.round}.md"
    report_path.write_text("\n".join(report(data, time.perf_counter() - t0, command, args.round)) + "\n")
    print(report_path.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
