"""The paper's initial exploratory phase, redone in our world: one search per learner (issue 20).

    python -m benchmarks.scripts.paper_explore [--workers 1]     # run the trials (resumable), then report
    python -m benchmarks.scripts.paper_explore --report-only     # rebuild the report from trials.csv

Table 1's values "gave the best performances for the different algorithms in an initial exploratory phase
(but we didn't search the parameter space exhaustively)" (section 4), in the paper's simulator. This script
is that phase in ours; its choices are the paper suite's third column (groups ``-explored``,
:mod:`benchmarks.suites.paper`), beside Table 1 and the safe reflex.

The protocol, fixed in this docstring before anything was measured (the commit that adds it precedes the
results):

- **Learners**: the paper's four, discrete/continuous action x discounted/average reward
  (:data:`benchmarks.suites.paper.VARIANTS`), each searched on its own, in ``WallFollowing-v1`` with the
  v1 env's paper reflex (the suite's first column's world).
- **Searched**: Table 1's learner parameters only, those the variant uses: α (``learning_rate``),
  λ (``trace_decay``), γ (``gamma``: the discount, and in every variant the traces' λγ), k_r
  (``receptive_field``), k_q (``initial_q``), δ (``nearest_lr``), δ_r (``neighbor_lr``, drawn as a fraction
  of δ so that the neighbours never move more than the nearest unit), β0 (``average_reward_lr``, the
  average-reward variants only) and ε (``exploration_rate``, Table 1's "exploration rate of discrete
  methods": the discrete variants only). Not searched: M = 5 actions (the task's action set), r_- and r_+
  (the task), and everything Table 1 does not list: f = 1/2 of section 2.1 and every option beyond the
  paper stay at the constructor's defaults (the paper form).
- **Ranges**: those of the zoo's sampler (:func:`sb3_cq.zoo.sample_caq_params`, which bracket Table 1):
  α 0.01-0.5 (log), λ 0-0.98, 1-γ 0.005-0.2 (log), k_r 0.05-0.5 (log), k_q 0.5-6, δ 1e-4-0.2 (log),
  δ_r/δ 0.01-0.5 (log), β0 0.01-0.5 (log); and ε 0-0.2.
- **Trials**: the same 17 for every variant: trial 0 is Table 1, trials 1-16 are the 16 points of one
  scrambled Sobol sequence in the 9 parameters (``scipy.stats.qmc.Sobol``, seed :data:`SOBOL_SEED`), each
  variant reading the coordinates of its own parameters; values rounded to 4 significant digits before
  running (what ran is what is written).
- **Seeds and budget**: the training seeds 1000-1002 (three of the tuning seeds 1000-1004, never the
  suite's 0-14: three, not five, to fit the shared 2-core machine, where a trial that fails often grows
  a map of over 1,000 units and runs at a few hundred steps/s), one run of the paper's 10,000 steps
  (40 episodes of 250) per trial and seed, through the suite's own runner
  (:func:`benchmarks.runner.execution.execute_run`), without evaluation episodes. 4 x 17 x 3 = 204 runs.
- **Objective**: what the paper compares its learners by: the learning curves of section 4 (failures,
  reward and steering per episode over the 40 episodes), judged by "both asymptotic performance and speed
  of learning". The reward is the task's own combination of them (-3 a failure, +0.1 a straight step in
  the lane), so the objective is a trial's **mean reward per episode over all 40 training episodes** (the
  area under its reward curve: speed and level together), averaged over the 3 seeds.
- **Constraint**: the paper's safety claim, "none of the robots collide at any stage of learning": a trial
  with a collision in any of its runs is not admissible (if no trial of a variant is admissible, the rule
  goes on without this condition, and the report says so).
- **Rule of choice**: per variant, the admissible trial with the highest objective; ties go to fewer mean
  failures per episode, then to the lower trial number (Table 1 first).
- **Outputs**: ``benchmarks/results/paper-explore/trials.csv`` (one row per run), ``report.md`` (every
  trial's means, the choices) and :data:`CHOSEN_YAML` (each variant's chosen settings, with the trial and
  its measurements in comments), which the paper suite reads for its ``-explored`` groups.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.paths import RESULTS, ROOT
from benchmarks.runner.specs import Phase, RunSpec

__all__ = [
    "CHOSEN_YAML",
    "OUT",
    "PARAMETERS",
    "ROOM",
    "SEEDS",
    "SOBOL_SEED",
    "STEPS",
    "TABLE_1",
    "VARIANTS",
    "TrialResult",
    "choose",
    "trial_settings",
    "trials",
]

#: The paper suite's room and four learners (benchmarks.suites.paper's, which a script may not import:
#: benchmarks/scripts/layers.py; tests/test_paper_exploration.py checks that they are the same).
ROOM = "WallFollowing-v1"
VARIANTS = (
    ("discrete", "discounted"),
    ("continuous", "discounted"),
    ("discrete", "average"),
    ("continuous", "average"),
)
OUT = RESULTS / "paper-explore"
CHOSEN_YAML = ROOT / "benchmarks" / "suites" / "paper_explored.yml"
SEEDS = range(1000, 1003)
STEPS = 10_000
N_SOBOL = 16
SOBOL_SEED = 2002  # the paper's year; fixed before the search ran

#: Table 1's value of every searched parameter (the constructor's defaults).
TABLE_1: dict[str, float] = {
    "learning_rate": 0.1,
    "trace_decay": 0.7,
    "gamma": 0.95,
    "receptive_field": 0.2,
    "initial_q": 3.0,
    "nearest_lr": 0.05,
    "neighbor_lr": 0.005,
    "average_reward_lr": 0.1,
    "exploration_rate": 0.0,
}

#: The Sobol coordinates, in order: (name, low, high, log scale). ``one_minus_gamma`` becomes γ and
#: ``neighbor_ratio`` δ_r = ratio · δ, as in the zoo's sampler.
PARAMETERS: tuple[tuple[str, float, float, bool], ...] = (
    ("learning_rate", 0.01, 0.5, True),
    ("trace_decay", 0.0, 0.98, False),
    ("one_minus_gamma", 0.005, 0.2, True),
    ("receptive_field", 0.05, 0.5, True),
    ("initial_q", 0.5, 6.0, False),
    ("nearest_lr", 1e-4, 0.2, True),
    ("neighbor_ratio", 0.01, 0.5, True),
    ("average_reward_lr", 0.01, 0.5, True),
    ("exploration_rate", 0.0, 0.2, False),
)


def _round(x: float, digits: int = 4) -> float:
    if x == 0.0:
        return 0.0
    return float(round(x, digits - 1 - math.floor(math.log10(abs(x)))))


def _scaled(u: float, low: float, high: float, log: bool) -> float:
    return math.exp(math.log(low) + u * (math.log(high) - math.log(low))) if log else low + u * (high - low)


def trials() -> list[dict[str, float]]:
    """Every trial's values of all 9 parameters: Table 1, then the Sobol points (rounded)."""
    from scipy.stats import qmc

    points = qmc.Sobol(d=len(PARAMETERS), scramble=True, seed=SOBOL_SEED).random(N_SOBOL)
    out = [dict(TABLE_1)]
    for point in points:
        raw = {
            name: _scaled(float(u), lo, hi, log)
            for u, (name, lo, hi, log) in zip(point, PARAMETERS, strict=True)
        }
        nearest = _round(raw["nearest_lr"])
        out.append(
            {
                "learning_rate": _round(raw["learning_rate"]),
                "trace_decay": _round(raw["trace_decay"]),
                "gamma": _round(1.0 - raw["one_minus_gamma"]),
                "receptive_field": _round(raw["receptive_field"]),
                "initial_q": _round(raw["initial_q"]),
                "nearest_lr": nearest,
                "neighbor_lr": _round(raw["neighbor_ratio"] * nearest),
                "average_reward_lr": _round(raw["average_reward_lr"]),
                "exploration_rate": _round(raw["exploration_rate"]),
            }
        )
    return out


def trial_settings(action_mode: str, reward_mode: str, values: dict[str, float]) -> dict[str, Any]:
    """The ContinuousActionQ arguments of one trial for one variant: its mode flags and the parameters
    that variant uses (β0 only with average reward, ε only with discrete actions)."""
    unused = set()
    if reward_mode != "average":
        unused.add("average_reward_lr")
    if action_mode != "discrete":
        unused.add("exploration_rate")
    return {
        "action_mode": action_mode,
        "reward_mode": reward_mode,
        **{k: v for k, v in values.items() if k not in unused},
    }


def _group(action_mode: str, reward_mode: str, trial: int) -> str:
    return f"explore-{action_mode}-{reward_mode}-t{trial}"


def specs() -> list[RunSpec]:
    out = []
    for trial, values in enumerate(trials()):
        for am, rm in VARIANTS:
            hp = tuple(trial_settings(am, rm, values).items())
            out += [
                RunSpec(
                    "caq",
                    _group(am, rm, trial),
                    seed,
                    (Phase(ROOM, STEPS, name="room"),),
                    hyperparams=hp,
                    eval_episodes=0,
                    hyperparams_source="Table 1" if trial == 0 else f"Sobol trial {trial}",
                )
                for seed in SEEDS
            ]
    return out


def run_row(result: dict[str, Any]) -> dict[str, Any]:
    """One run's row of trials.csv: its spec, and its training curve's means."""
    spec, episodes = result["spec"], [e for e in result["episodes"] if e["phase"] == "room"]
    hp = dict(spec["hyperparams"])
    group = spec["group"]
    tail = episodes[-5:]
    return {
        "variant": f"{hp['action_mode']}-{hp['reward_mode']}",
        "trial": int(group.rsplit("-t", 1)[1]),
        "seed": int(spec["seed"]),
        **{k: hp.get(k, "") for k in TABLE_1},
        "episodes": len(episodes),
        "mean_reward": float(np.mean([e["reward"] for e in episodes])),
        "mean_failures": float(np.mean([e["failures"] for e in episodes])),
        "mean_steer": float(np.mean([e["steer"] for e in episodes])),
        "final_reward": float(np.mean([e["reward"] for e in tail])),
        "final_failures": float(np.mean([e["failures"] for e in tail])),
        "collisions": int(sum(e["collisions"] for e in episodes)),
        "n_units": float(result["summary"]["n_units"]),
        "steps_per_second": float(result["summary"]["room/steps_per_second"]),
    }


@dataclass(frozen=True)
class TrialResult:
    """One trial of one variant, over its seeds."""

    variant: str
    trial: int
    mean_reward: float  # the objective
    mean_failures: float
    collisions: int  # total over its runs

    @property
    def admissible(self) -> bool:
        return self.collisions == 0


def trial_results(rows: Iterable[dict[str, Any]]) -> list[TrialResult]:
    by: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for r in rows:
        by.setdefault((str(r["variant"]), int(r["trial"])), []).append(r)
    return [
        TrialResult(
            variant,
            trial,
            float(np.mean([float(r["mean_reward"]) for r in part])),
            float(np.mean([float(r["mean_failures"]) for r in part])),
            int(sum(int(r["collisions"]) for r in part)),
        )
        for (variant, trial), part in sorted(by.items())
    ]


def choose(results: Sequence[TrialResult]) -> dict[str, tuple[TrialResult, bool]]:
    """The rule of choice (the docstring's protocol), per variant: (chosen trial, whether it was chosen
    among collision-free trials). Highest objective; ties: fewer failures, then the lower trial number."""
    out: dict[str, tuple[TrialResult, bool]] = {}
    for variant in dict.fromkeys(r.variant for r in results):
        mine = [r for r in results if r.variant == variant]
        safe = [r for r in mine if r.admissible]
        pool = safe or mine
        best = min(pool, key=lambda r: (-r.mean_reward, r.mean_failures, r.trial))
        out[variant] = (best, bool(safe))
    return out


def _fmt(x: float, digits: int = 2) -> str:
    return f"{x:,.{digits}f}"


def _settings_text(variant: str, row: dict[str, Any]) -> str:
    am, rm = variant.split("-")
    values = trial_settings(am, rm, {k: float(row[k]) for k in TABLE_1 if row[k] != ""})
    return ", ".join(f"{k} {v:g}" for k, v in values.items() if k not in ("action_mode", "reward_mode"))


def report(rows: list[dict[str, Any]], meta: dict[str, Any]) -> tuple[str, str]:
    """(report.md, the YAML of the choices) from trials.csv's rows and meta.json."""
    results = trial_results(rows)
    chosen = choose(results)
    first = {(str(r["variant"]), int(r["trial"])): r for r in rows}
    lines = [
        "# The paper's exploratory phase, per learner",
        "",
        f"Written by `python -m benchmarks.scripts.paper_explore --report-only` from `trials.csv` "
        f"({meta['n_runs']} runs of {STEPS:,} steps in {ROOM}, seeds {SEEDS.start}-{SEEDS.stop - 1}; "
        f"sb3_cq + wallfollow source hash {', '.join(meta['code_versions'])}), run by "
        + "; ".join(
            f"`{x['command']}` (git {x['git_commit']}, {x['workers']} worker(s), {x['runs_executed']} runs, "
            f"{x['wall_seconds'] / 60:.1f} min, finished {x['finished_utc']} UTC)"
            for x in meta["sessions"]
        )
        + ". The protocol is the docstring of `benchmarks/scripts/paper_explore.py`, committed before "
        "these runs: trial 0 is Table 1, trials 1-16 a scrambled Sobol sequence over Table 1's parameters; "
        "objective: mean reward per training episode over all 40 episodes (mean over the seeds); a trial "
        "that collided in any run is not admissible; ties: fewer failures, then the lower trial.",
        "",
        "| learner | chosen trial | objective (Table 1's) | failures per episode (Table 1's) | settings |",
        "| --- | --- | --- | --- | --- |",
    ]
    table1 = {r.variant: r for r in results if r.trial == 0}
    for variant, (best, safe) in chosen.items():
        t1 = table1.get(variant)
        note = "" if safe else " (no collision-free trial: chosen among all)"
        lines.append(
            f"| {variant} | {best.trial}{note} "
            f"| {_fmt(best.mean_reward)} ({_fmt(t1.mean_reward) if t1 else 'n/a'}) "
            f"| {_fmt(best.mean_failures)} ({_fmt(t1.mean_failures) if t1 else 'n/a'}) "
            f"| {_settings_text(variant, first[(variant, best.trial)])} |"
        )
    for variant in chosen:
        lines += [
            "",
            f"## {variant}",
            "",
            "Per trial, mean ± sd over the seeds: the objective (mean reward per episode over the 40), "
            "failures per episode over the 40, the last 5 episodes' reward and failures, collisions (total), "
            "units at the end, learn() steps/s (median).",
            "",
            "| trial | objective | failures | final reward | final failures | collisions | units | steps/s "
            "| settings |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for r in (x for x in results if x.variant == variant):
            part = [row for row in rows if row["variant"] == variant and int(row["trial"]) == r.trial]

            def col(key: str, part: list[dict[str, Any]] = part) -> np.ndarray:
                return np.array([float(x[key]) for x in part])

            mark = " **(chosen)**" if chosen[variant][0].trial == r.trial else ""
            lines.append(
                f"| {r.trial}{mark} "
                f"| {_fmt(r.mean_reward)} ± {_fmt(float(np.std(col('mean_reward'), ddof=1)))} "
                f"| {_fmt(r.mean_failures)} | {_fmt(float(np.mean(col('final_reward'))))} "
                f"| {_fmt(float(np.mean(col('final_failures'))))} | {r.collisions} "
                f"| {_fmt(float(np.mean(col('n_units'))), 0)} "
                f"| {_fmt(float(np.median(col('steps_per_second'))), 0)} "
                f"| {_settings_text(variant, part[0])} |"
            )
    yaml_lines = [
        "# The paper suite's third column (groups -explored): each learner's settings from the exploratory",
        "# phase, written by `python -m benchmarks.scripts.paper_explore` (benchmarks/results/paper-explore/",
        "# report.md; protocol in that script's docstring). Everything not named is Table 1's.",
    ]
    for variant, (best, _) in chosen.items():
        am, rm = variant.split("-")
        row = first[(variant, best.trial)]
        values = trial_settings(am, rm, {k: float(row[k]) for k in TABLE_1 if row[k] != ""})
        t1 = table1.get(variant)
        yaml_lines += [
            f"{variant}:",
            f"  trial: {best.trial}",
            f"  # objective {best.mean_reward:.4f} (Table 1: {t1.mean_reward:.4f}), failures per episode "
            f"{best.mean_failures:.4f} (Table 1: {t1.mean_failures:.4f}), collisions {best.collisions}"
            if t1
            else f"  # objective {best.mean_reward:.4f}",
            "  settings:",
            *(f"    {k}: {v!r}" for k, v in values.items() if k not in ("action_mode", "reward_mode")),
        ]
    return "\n".join(lines) + "\n", "\n".join(yaml_lines) + "\n"


CSV_COLUMNS = (
    "variant",
    "trial",
    "seed",
    *TABLE_1,
    "episodes",
    "mean_reward",
    "mean_failures",
    "mean_steer",
    "final_reward",
    "final_failures",
    "collisions",
    "n_units",
    "steps_per_second",
)


def _write(rows: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    import csv
    import json

    OUT.mkdir(parents=True, exist_ok=True)
    rows = sorted(rows, key=lambda r: (r["variant"], int(r["trial"]), int(r["seed"])))
    with (OUT / "trials.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    (OUT / "meta.json").write_text(json.dumps(meta, indent=1) + "\n")


def _read() -> tuple[list[dict[str, Any]], dict[str, Any]]:
    import csv
    import json

    with (OUT / "trials.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    return rows, json.loads((OUT / "meta.json").read_text())


def main(argv: list[str] | None = None) -> int:
    import shlex
    import sys

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--report-only", action="store_true", help="rebuild report.md and the YAML only")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    if not args.report_only:
        from benchmarks.paths import git_revision
        from benchmarks.runner.pool import run_local
        from benchmarks.runner.store import load_raw, save_raw

        planned = specs()
        saved = load_raw(OUT)
        todo = [s for s in planned if s.run_id not in saved]
        t0 = time.perf_counter()
        started = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())
        code = git_revision()  # the code that runs this session's trials (read before they run)
        if todo:
            run_local(
                todo, workers=args.workers, progress=not args.no_progress, sink=lambda r: save_raw(OUT, r)
            )
        raw = load_raw(OUT)
        rows = [run_row(raw[s.run_id]) for s in planned if s.run_id in raw]
        previous = _read()[1] if (OUT / "meta.json").exists() and saved else {}
        argv_text = " ".join(shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv))
        session = {
            "command": f"python -m benchmarks.scripts.paper_explore {argv_text}".strip(),
            "git_commit": code,
            "workers": args.workers,
            "runs_executed": len(todo),
            "started_utc": started,
            "finished_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
            "wall_seconds": time.perf_counter() - t0,
        }
        sessions = [*previous.get("sessions", []), session] if todo or not previous else previous["sessions"]
        meta = {
            "n_runs": len(rows),
            "n_planned": len(planned),
            # the hash of sb3_cq's and wallfollow's sources that each run recorded
            "code_versions": sorted(
                {str(raw[s.run_id]["summary"]["code_version"]) for s in planned if s.run_id in raw}
            ),
            "sessions": sessions,
        }
        _write(rows, meta)
    rows, meta = _read()
    text, chosen = report(rows, meta)
    (OUT / "report.md").write_text(text)
    if int(meta["n_runs"]) == int(meta["n_planned"]):
        CHOSEN_YAML.write_text(chosen)
    else:
        print(f"{meta['n_runs']} of {meta['n_planned']} runs: no choice written to {CHOSEN_YAML}")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
