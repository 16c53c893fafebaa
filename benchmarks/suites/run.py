"""Run a named benchmark suite and write its results, plots and report.

    python -m benchmarks.suites quick|paper|baselines|gym-tasks [--workers N] [--ray-address ADDR] [--out DIR]

- ``paper``: the paper's section 4, 15 runs each, 40 episodes of 250 steps (10,000 steps), Table 1:
  the reflex-only robot (both rooms), the four learners (figures 3, 4, 5, 7, trajectories of figure 6),
  re-training in the furnished room after the room (figures 8 and 9) and learning the furnished room
  from scratch (the shaping effect), with the paper reflex and the safe one
  (:mod:`benchmarks.suites.paper`).
- ``baselines``: SB3's DQN (WallFollowingDiscrete-v1), PPO and SAC (WallFollowing-v1) with the shipped
  RL-Zoo settings, and residual SAC (SAC learning a correction of the reflex, ``residual-sac``), against
  continuous discounted CAQ with Table 1 (``caq``) and with its tuned settings (``caq-tuned``,
  ``caq_tuned.yml``), at 10,000 and 100,000 steps (:mod:`benchmarks.suites.baselines`).
- ``gym-tasks``: CAQ (tuned), its reflex alone, RL Zoo's tuned SAC/TD3/PPO/DQN and residual SAC on
  Pendulum-v1, MountainCarContinuous-v0, LunarLanderContinuous-v3 and CartPole-v1, at RL Zoo's budgets
  and a tenth of them, each task with its safety count (:mod:`benchmarks.suites.gym_tasks`).
- ``quick``: the paper and baselines suites in miniature (fewer seeds and steps), through the same code;
  ``gym-quick``: the gym-tasks suite in miniature (Pendulum and CartPole, a few hundred steps).

Runs go to a local process pool (``--workers``, default: the number of cores) or, with
``--ray-address`` (``auto``, ``ray://host:port``, or ``local`` to start a local instance), to a Ray
cluster (:mod:`benchmarks.runner.pool`), in the order of :func:`schedule`; each run is seeded by its spec,
so both give the same per-seed results.

Results land in ``benchmarks/results/<suite>/`` (or ``--out``): ``runs.csv`` (one row per run),
``episodes/<run_id>.csv`` (the raw per-episode training metrics of each run), ``evaluation.csv``,
``trajectories.csv``, ``specs.json``, ``meta.json``, then the PNG plots and ``report.md`` written by
:mod:`benchmarks.report` (``python -m benchmarks.report DIR`` rebuilds them from the CSVs alone).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from benchmarks.paths import RESULTS
from benchmarks.runner.machine import machine_info
from benchmarks.runner.pool import cost, run_local, run_ray
from benchmarks.runner.specs import ALGORITHMS, RunSpec
from benchmarks.runner.store import load_raw, raw_dir, restore_raw, save_raw, write_results
from benchmarks.suites.baselines import BaselineSizes, baseline_specs
from benchmarks.suites.gym_tasks import CART_POLE, PENDULUM, GymSizes, gym_specs, priority
from benchmarks.suites.paper import PaperSizes, paper_specs

__all__ = ["SUITES", "main", "run_suite", "schedule", "suite_specs"]

#: The miniature gym-tasks suite's settings over the zoo's, so that a few hundred steps go through every
#: part of each algorithm quickly (a PPO rollout shorter than the budget, off-policy learning starting
#: within it, for a few gradient steps).
GYM_QUICK_OVERRIDES = (
    ("ppo", (("n_steps", 64), ("batch_size", 64))),
    ("sac", (("learning_starts", 250),)),
    ("td3", (("learning_starts", 250),)),
    ("dqn", (("learning_starts", 100), ("train_freq", 64), ("gradient_steps", 8))),
)

SUITES: dict[str, tuple[PaperSizes | None, BaselineSizes | None, GymSizes | None]] = {
    "quick": (
        PaperSizes(seeds=2, steps=2_500, shaping_cap=5_000, eval_episodes=2),
        BaselineSizes(caq_seeds=2, baseline_seeds=2, budgets=(("1k", 1_000), ("2k", 2_000)), eval_episodes=2),
        None,
    ),
    "paper": (PaperSizes(seeds=15, steps=10_000, shaping_cap=50_000, eval_episodes=10), None, None),
    "baselines": (
        None,
        BaselineSizes(
            caq_seeds=15, baseline_seeds=5, budgets=(("10k", 10_000), ("100k", 100_000)), eval_episodes=10
        ),
        None,
    ),
    "gym-tasks": (
        None,
        None,
        GymSizes(caq_seeds=10, baseline_seeds=5, eval_episodes=10, caq_eval_episodes=100),
    ),
    "gym-quick": (
        None,
        None,
        GymSizes(
            caq_seeds=2,
            baseline_seeds=1,
            eval_episodes=1,
            tasks=(PENDULUM, CART_POLE),
            full_steps=300,
            overrides=GYM_QUICK_OVERRIDES,
        ),
    ),
}


def suite_specs(name: str) -> list[RunSpec]:
    """Every run of the suite ``name`` (:data:`SUITES`)."""
    if name not in SUITES:
        raise ValueError(f"unknown suite {name!r}: expected one of {sorted(SUITES)}")
    paper, baselines, gym = SUITES[name]
    return (
        (paper_specs(paper) if paper else [])
        + (baseline_specs(baselines) if baselines else [])
        + (gym_specs(gym) if gym else [])
    )


def schedule(specs: list[RunSpec]) -> list[RunSpec]:
    """Submission order: the short budgets first, and within a budget the cheapest runs first, so that
    a suite stopped early (a deadline) holds every cheap run complete and only the costliest (SAC at the
    long budget) partial; the paper suite has no budgets and goes costliest first (better packing).
    The gym-tasks suite goes by task first (:func:`benchmarks.suites.gym_tasks.priority`: Pendulum and
    MountainCar, then CartPole, then LunarLander), each at the tenth budget before the full one."""
    return sorted(
        specs, key=lambda s: (*priority(s), s.total_steps, cost(s)) if s.budget else (0, 0, 0, -cost(s))
    )


def _now_started(t0: float) -> str:
    return time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(time.time() - (time.perf_counter() - t0)))


def _sessions(previous: dict[str, Any]) -> list[dict[str, Any]]:
    """The sessions that produced a resumed suite's saved runs (older meta files had none: one)."""
    if not previous:
        return []
    if "sessions" in previous:
        return list(previous["sessions"])
    return [
        {
            k: previous.get(k)
            for k in ("command", "git_commit", "environment", "backend", "started_utc", "finished_utc")
        }
        | {"runs_executed": None}  # not recorded by older versions
    ]


def run_suite(
    name: str,
    workers: int | None = None,
    ray_address: str | None = None,
    out: Path | None = None,
    argv: list[str] | None = None,
    specs: list[RunSpec] | None = None,
    progress: bool = True,
    report: bool = True,
    resume: bool = False,
    algos: tuple[str, ...] | None = None,
    note: str | None = None,
    max_steps: int | None = None,
    envs: tuple[str, ...] | None = None,
) -> Path:
    """Run the suite ``name`` (or the given ``specs``) and write everything under ``out``.

    With ``resume``, runs already saved under ``out/raw/`` are not run again (their saved results are
    used; the runs of ``out``'s CSVs are first restored there, :func:`restore_raw`, as raw/ is not
    committed); ``algos`` restricts which runs are executed now (the others are not run; with ``resume``
    their saved results still count); ``max_steps`` leaves out, this time, every run of more steps
    (the longest runs, for a session without the time for them); ``envs`` runs now only the runs whose
    first phase is on one of these env ids (e.g. one Gymnasium task while another session runs the rest).
    The report states how many of the
    planned runs are present, and lists the others as not run.
    """
    specs = suite_specs(name) if specs is None else specs
    workers = workers or os.cpu_count() or 1
    out = Path(out) if out is not None else RESULTS / name
    if not resume and raw_dir(out).exists():
        for stale in raw_dir(out).glob("*.json"):
            stale.unlink()
    if resume and (restored := restore_raw(out)) and progress:
        print(f"--resume: {restored} saved runs restored from the CSVs in {out} (raw/ is not committed)")
    saved = load_raw(out) if resume else {}
    todo = [
        s
        for s in specs
        if s.run_id not in saved
        and (algos is None or s.algo in algos)
        and (max_steps is None or s.total_steps <= max_steps)
        and (envs is None or s.phases[0].env_id in envs)
    ]
    meta = machine_info()
    previous = json.loads((out / "meta.json").read_text()) if resume and (out / "meta.json").exists() else {}
    command = " ".join(shlex.quote(a) for a in (argv if argv is not None else sys.argv))
    meta.update(
        suite=name,
        command=command,
        commands=[*previous.get("commands", []), command] if resume else [command],
        backend=f"ray ({ray_address})" if ray_address else f"local process pool ({workers} workers)",
        workers=workers,
        n_planned=len(specs),
        environment={k: os.environ[k] for k in ("PYTHONPATH", "BENCH_CODE_COMMIT") if k in os.environ},
        started_utc=previous.get("started_utc")
        if resume and previous
        else time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
    )
    t0 = time.perf_counter()
    run = run_ray if ray_address else run_local
    kwargs = {"address": ray_address} if ray_address else {}
    if todo:
        run(schedule(todo), workers=workers, progress=progress, sink=lambda r: save_raw(out, r), **kwargs)
    results_by_id = load_raw(out)
    planned = {s.run_id for s in specs}
    results = [r for rid, r in results_by_id.items() if rid in planned]
    meta["finished_utc"] = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())
    meta["wall_seconds"] = (
        previous.get("wall_seconds", 0.0) + time.perf_counter() - t0 if resume else (time.perf_counter() - t0)
    )
    meta["notes"] = (
        [*previous.get("notes", []), *([note] if note else [])] if resume else ([note] if note else [])
    )
    meta["n_runs"] = len(results)
    meta["missing_runs"] = sorted(planned - {r["summary"]["run_id"] for r in results})
    meta["sessions"] = [
        *_sessions(previous),
        {
            "command": command,
            "git_commit": meta["git_commit"],
            "environment": meta["environment"],
            "backend": meta["backend"],
            "started_utc": meta["started_utc"] if not previous else _now_started(t0),
            "finished_utc": meta["finished_utc"],
            "runs_executed": len(todo),
            "max_steps": max_steps,
        },
    ]
    write_results(out, results, meta)
    if report:
        from benchmarks.report import build_report

        build_report(out)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.suites", description=__doc__.split("\n\n")[0])
    parser.add_argument("suite", choices=sorted(SUITES))
    parser.add_argument("--workers", type=int, default=None, help="local worker processes (default: cores)")
    parser.add_argument(
        "--ray-address",
        default=None,
        help="run on Ray: 'auto', 'ray://host:port', or 'local' to start a local instance",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="output folder (default: benchmarks/results/SUITE)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress display")
    parser.add_argument(
        "--resume",
        action="store_true",
        help="keep the runs already saved in OUT/raw/ and run only the missing ones",
    )
    parser.add_argument("--note", default=None, help="a free-text note for the report's header")
    parser.add_argument(
        "--algos", default=None, help="comma-separated algorithms to run now (e.g. dqn,ppo,sac); default: all"
    )
    parser.add_argument(
        "--max-steps",
        type=int,
        default=None,
        help="leave out (this time) every run of more than this many steps; they stay 'not run'",
    )
    parser.add_argument(
        "--envs", default=None, help="comma-separated env ids whose runs to run now (default: all)"
    )
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers must be at least 1, got {args.workers}")
    full_argv = ["python", "-m", "benchmarks.suites", *(sys.argv[1:] if argv is None else argv)]
    algos = tuple(args.algos.split(",")) if args.algos else None
    if algos is not None and not set(algos) <= set(ALGORITHMS):
        parser.error(
            f"--algos: unknown {sorted(set(algos) - set(ALGORITHMS))}; expected some of {ALGORITHMS}"
        )
    out = run_suite(
        args.suite,
        args.workers,
        args.ray_address,
        args.out,
        argv=full_argv,
        progress=not args.no_progress,
        resume=args.resume,
        note=args.note,
        algos=algos,
        max_steps=args.max_steps,
        envs=tuple(args.envs.split(",")) if args.envs else None,
    )
    print(f"results, plots and report: {out}/report.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
