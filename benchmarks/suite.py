"""Run a named benchmark suite and write its results, plots and report.

    python -m benchmarks.suite quick|paper|baselines|gym-tasks [--workers N] [--ray-address ADDR] [--out DIR]

- ``paper``: the paper's section 4, 15 runs each, 40 episodes of 250 steps (10,000 steps), Table 1:
  the reflex-only robot (both rooms), the four learners (figures 3, 4, 5, 7, trajectories of figure 6),
  re-training in the furnished room after the room (figures 8 and 9) and learning the furnished room
  from scratch (the shaping effect).
  Every experiment runs twice: with the v1 envs' "paper" reflex (groups ``reflex-room``, ...) and with
  ``reflex="safe"`` (the same groups with a ``-safe`` suffix).
- ``baselines``: SB3's DQN (WallFollowingDiscrete-v1), PPO and SAC (WallFollowing-v1) with the shipped
  RL-Zoo settings, and residual SAC (SAC learning a correction of the reflex, ``residual-sac``), against
  continuous discounted CAQ with Table 1 (``caq``) and with its tuned settings (``caq-tuned``,
  ``caq_tuned.yml``), at 10,000 and 100,000 steps.
- ``gym-tasks``: CAQ (tuned), its reflex alone, RL Zoo's tuned SAC/TD3/PPO/DQN and residual SAC on
  Pendulum-v1, MountainCarContinuous-v0, LunarLanderContinuous-v3 and CartPole-v1, at RL Zoo's budgets
  and a tenth of them, each task with its safety count (:mod:`benchmarks.gym_tasks`).
- ``quick``: the paper and baselines suites in miniature (fewer seeds and steps), through the same code;
  ``gym-quick``: the gym-tasks suite in miniature (Pendulum and CartPole, a few hundred steps).

Runs go to a local process pool (``--workers``, default: the number of cores) or, with
``--ray-address`` (``auto``, ``ray://host:port``, or ``local`` to start a local instance), to a Ray
cluster; each run is seeded by its spec, so both give the same per-seed results.

Results land in ``benchmarks/results/<suite>/`` (or ``--out``): ``runs.csv`` (one row per run),
``episodes/<run_id>.csv`` (the raw per-episode training metrics of each run), ``evaluation.csv``,
``trajectories.csv``, ``specs.json``, ``meta.json``, then the PNG plots and ``report.md`` written by
:mod:`benchmarks.report` (``python -m benchmarks.report DIR`` rebuilds them from the CSVs alone).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import shlex
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmarks.groups import SAFE_SUFFIX, VARIANTS, variant_group
from benchmarks.gym_tasks import CART_POLE, PENDULUM, GymSizes, gym_specs, priority
from benchmarks.runs import ALGORITHMS, Phase, RunSpec, execute_run, zoo_hyperparams

RESULTS_DIR = Path(__file__).resolve().parent / "results"

ROOM = "WallFollowing-v1"
ROOM_DISCRETE = "WallFollowingDiscrete-v1"
FURNISHED = "WallFollowingFurnished-v1"

#: Baselines: algorithm -> env id (the issue: DQN on the discrete-action room, PPO and SAC on the Box one).
BASELINE_ENVS = {"dqn": ROOM_DISCRETE, "ppo": ROOM, "sac": ROOM}

#: Relative cost of one learning step, for the progress display's time-left estimate and for
#: scheduling the longest runs first (measured roughly on this machine; only the ETA depends on them).
STEP_COST = {
    "reflex": 0.5, "caq": 1.0, "dqn": 12.0, "ppo": 6.0, "sac": 80.0, "td3": 70.0, "residual_sac": 85.0,
}  # fmt: skip

#: The paper suite's second column: every experiment again with the env's "safe" reflex (the ``-v0``
#: ids' reflex, ~0.1 failures per episode in the room), groups named with SAFE_SUFFIX.
SAFE = (("reflex", "safe"),)

#: Residual SAC's correction range (a fraction of the action range: sb3_cq.residual's default).
RESIDUAL_SCALE = 0.5


@dataclass(frozen=True)
class PaperSizes:
    seeds: int
    steps: int  # learning steps per experiment (the paper: 10,000 = 40 episodes)
    shaping_cap: int  # budget cap when learning the furnished room until "learned"
    eval_episodes: int


@dataclass(frozen=True)
class BaselineSizes:
    caq_seeds: int
    baseline_seeds: int
    budgets: tuple[tuple[str, int], ...]
    eval_episodes: int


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


def paper_specs(sizes: PaperSizes) -> list[RunSpec]:
    """Every experiment of the paper's section 4 (seeds 0 .. seeds-1 for each), with the v1 envs' paper
    reflex, then all of them again with the safe reflex (groups suffixed ``-safe``)."""
    return _paper_specs(sizes) + _paper_specs(sizes, SAFE, SAFE_SUFFIX)


def _paper_specs(sizes: PaperSizes, env_kwargs: tuple = (), suffix: str = "") -> list[RunSpec]:
    specs: list[RunSpec] = []
    seeds = range(sizes.seeds)

    def phase(env_id: str, steps: int, **kw: Any) -> Phase:
        return Phase(env_id, steps, env_kwargs=env_kwargs, **kw)

    for env_id, group in ((ROOM, "reflex-room"), (FURNISHED, "reflex-furnished")):
        specs += [
            RunSpec(
                "reflex",
                group + suffix,
                s,
                (phase(env_id, sizes.steps, name="room" if env_id == ROOM else "furnished"),),
                eval_episodes=0,
                record_trajectory=True,
                hyperparams_source="the env's reflex",
            )
            for s in seeds
        ]
    for action_mode, reward_mode in VARIANTS:
        hp = (("action_mode", action_mode), ("reward_mode", reward_mode))
        specs += [
            RunSpec(
                "caq",
                variant_group(action_mode, reward_mode) + suffix,
                s,
                (phase(ROOM, sizes.steps, name="room"),),
                hyperparams=hp,
                eval_episodes=sizes.eval_episodes,
                record_trajectory=True,
                hyperparams_source="Table 1 (constructor defaults)",
            )
            for s in seeds
        ]
    best = (("action_mode", "continuous"), ("reward_mode", "discounted"))
    # Figures 8-9: learn in the room, then re-train in the furnished room with the same map. The
    # furnished phase runs at least the paper's 10,000 steps, and on until "learned" (capped), which
    # also measures the shaping effect's "after the room" arm.
    furnished_after = phase(
        FURNISHED, sizes.shaping_cap, until_learned=True, min_steps=sizes.steps, name="furnished"
    )
    specs += [
        RunSpec(
            "caq",
            "retrain-furnished" + suffix,
            s,
            (phase(ROOM, sizes.steps, name="room"), furnished_after),
            hyperparams=best,
            eval_episodes=sizes.eval_episodes,
            record_trajectory=True,
            hyperparams_source="Table 1 (constructor defaults)",
        )
        for s in seeds
    ]
    # Shaping, "from scratch" arm: the furnished room only, same stopping rule and cap.
    specs += [
        RunSpec(
            "caq",
            "scratch-furnished" + suffix,
            s,
            (furnished_after,),
            hyperparams=best,
            eval_episodes=sizes.eval_episodes,
            record_trajectory=True,
            hyperparams_source="Table 1 (constructor defaults)",
        )
        for s in seeds
    ]
    return specs


def baseline_specs(sizes: BaselineSizes) -> list[RunSpec]:
    """CAQ (continuous, discounted; Table 1 and tuned) against DQN, PPO, SAC and residual SAC with the
    shipped zoo settings."""
    specs: list[RunSpec] = []
    caq_hp = (("action_mode", "continuous"), ("reward_mode", "discounted"))
    tuned, _, tuned_source = zoo_hyperparams("caq", ROOM, conf="tuned")
    sac, sac_envs, sac_source = zoo_hyperparams("sac", ROOM)
    for budget, steps in sizes.budgets:
        specs += [
            RunSpec(
                "caq",
                "caq",
                s,
                (Phase(ROOM, steps, name="room"),),
                hyperparams=caq_hp,
                eval_episodes=sizes.eval_episodes,
                budget=budget,
                hyperparams_source="Table 1 (constructor defaults)",
            )
            for s in range(sizes.caq_seeds)
        ]
        # the reflex-only robot CAQ starts from, as a reference line (it does not learn)
        specs += [
            RunSpec(
                "reflex",
                "reflex",
                s,
                (Phase(ROOM, steps, name="room"),),
                eval_episodes=sizes.eval_episodes,
                budget=budget,
                hyperparams_source="the env's reflex",
            )
            for s in range(sizes.baseline_seeds)
        ]
        for algo, env_id in BASELINE_ENVS.items():
            kwargs, n_envs, source = baseline_settings(algo, env_id)
            specs += [
                RunSpec(
                    algo,
                    algo,
                    s,
                    (Phase(env_id, steps, name="room"),),
                    hyperparams=tuple(sorted(kwargs.items())),
                    n_envs=n_envs,
                    eval_episodes=sizes.eval_episodes,
                    budget=budget,
                    hyperparams_source=source,
                )
                for s in range(sizes.baseline_seeds)
            ]
        # Added after the first baselines runs: new groups only, so that the groups above keep their
        # run ids and a `--resume` adds these without touching them.
        specs += [
            RunSpec(
                "caq",
                "caq-tuned",
                s,
                (Phase(ROOM, steps, name="room"),),
                hyperparams=tuple(sorted(tuned.items())),
                eval_episodes=sizes.eval_episodes,
                budget=budget,
                hyperparams_source=tuned_source,
            )
            for s in range(sizes.caq_seeds)
        ]
        specs += [
            RunSpec(
                "residual_sac",
                "residual-sac",
                s,
                (Phase(ROOM, steps, name="room"),),
                hyperparams=tuple(sorted(sac.items())),
                n_envs=sac_envs,
                eval_episodes=sizes.eval_episodes,
                budget=budget,
                hyperparams_source=f"{sac_source} (SAC's), on ResidualReflexWrapper(scale={RESIDUAL_SCALE})",
                extra=(("residual_scale", RESIDUAL_SCALE),),
            )
            for s in range(sizes.baseline_seeds)
        ]
    return specs


def baseline_settings(algo: str, env_id: str) -> tuple[dict[str, Any], int, str]:
    """The shipped RL-Zoo YAML entry, or SB3's own defaults (labelled so) when there is none."""
    try:
        return zoo_hyperparams(algo, env_id)
    except (FileNotFoundError, KeyError):
        return {"policy": "MlpPolicy"}, 1, "SB3 defaults (no shipped YAML entry)"


def suite_specs(name: str) -> list[RunSpec]:
    if name not in SUITES:
        raise ValueError(f"unknown suite {name!r}: expected one of {sorted(SUITES)}")
    paper, baselines, gym = SUITES[name]
    return (
        (paper_specs(paper) if paper else [])
        + (baseline_specs(baselines) if baselines else [])
        + (gym_specs(gym) if gym else [])
    )


def cost(spec: RunSpec) -> float:
    return STEP_COST[spec.algo] * spec.total_steps


# --------------------------------------------------------------------------------------------------
# Executors
# --------------------------------------------------------------------------------------------------


def _worker_init() -> None:
    import torch

    torch.set_num_threads(1)
    os.environ.setdefault("OMP_NUM_THREADS", "1")


class Progress:
    """Runs done and time left, on stderr (tqdm, weighted by each run's expected cost)."""

    def __init__(self, specs: list[RunSpec], enabled: bool = True) -> None:
        from tqdm.auto import tqdm

        self.total_runs = len(specs)
        self.done = 0
        self.bar = tqdm(
            total=round(sum(cost(s) for s in specs)),
            unit="cost",
            disable=not enabled,
            bar_format="{desc} |{bar}| {percentage:3.0f}% [{elapsed}<{remaining}]",
            file=sys.stderr,
        )
        self._describe()

    def _describe(self) -> None:
        self.bar.set_description_str(f"runs {self.done}/{self.total_runs}")

    def update(self, spec: RunSpec) -> None:
        self.done += 1
        self._describe()
        self.bar.update(round(cost(spec)))

    def close(self) -> None:
        self.bar.close()


def schedule(specs: list[RunSpec]) -> list[RunSpec]:
    """Submission order: the short budgets first, and within a budget the cheapest runs first, so that
    a suite stopped early (a deadline) holds every cheap run complete and only the costliest (SAC at the
    long budget) partial; the paper suite has no budgets and goes costliest first (better packing).
    The gym-tasks suite goes by task first (:func:`benchmarks.gym_tasks.priority`: Pendulum and
    MountainCar, then CartPole, then LunarLander), each at the tenth budget before the full one."""
    return sorted(
        specs, key=lambda s: (*priority(s), s.total_steps, cost(s)) if s.budget else (0, 0, 0, -cost(s))
    )


Sink = Callable[[dict[str, Any]], None]


def run_local(
    specs: list[RunSpec], workers: int, progress: bool = True, sink: Sink | None = None
) -> list[dict[str, Any]]:
    """Execute specs over a local process pool (spawned workers, one torch thread each)."""
    bar = Progress(specs, progress)
    results: list[dict[str, Any]] = []
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init) as pool:
        pending = {pool.submit(execute_run, s): s for s in schedule(specs)}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                spec = pending.pop(fut)
                results.append(fut.result())
                if sink:
                    sink(results[-1])
                bar.update(spec)
    bar.close()
    return results


def _ray_task(spec: RunSpec) -> dict[str, Any]:
    _worker_init()
    return execute_run(spec)


def run_ray(
    specs: list[RunSpec], address: str, workers: int, progress: bool = True, sink: Sink | None = None
) -> list[dict[str, Any]]:
    """Execute specs as Ray tasks (1 CPU each) on the cluster at ``address``; ``local`` starts a local
    instance with ``workers`` CPUs. The ``benchmarks`` package is shipped to the workers with
    ``runtime_env.py_modules``; sb3-cq itself must be installed on every node."""
    import ray

    runtime_env = {
        "py_modules": [str(Path(__file__).resolve().parent)],
        "excludes": ["results/"],
        "env_vars": {"OMP_NUM_THREADS": "1"},
    }
    owns = not ray.is_initialized()
    if owns:
        if address == "local":
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                runtime_env=runtime_env,
                log_to_driver=False,
                configure_logging=False,
            )
        else:
            ray.init(address=address, runtime_env=runtime_env, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(_ray_task)
        refs = {task.remote(s): s for s in schedule(specs)}
        bar = Progress(specs, progress)
        results: list[dict[str, Any]] = []
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                spec = refs.pop(ref)
                results.append(ray.get(ref))
                if sink:
                    sink(results[-1])
                bar.update(spec)
        bar.close()
    finally:
        if owns:
            ray.shutdown()
    return results


# --------------------------------------------------------------------------------------------------
# Writing results
# --------------------------------------------------------------------------------------------------


def machine_info() -> dict[str, Any]:
    """The machine, the package versions and the code version, for the report's header."""
    import importlib.metadata as md
    import platform
    import subprocess

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    versions = {}
    for pkg in (
        "sb3-cq",
        "stable-baselines3",
        "gymnasium",
        "torch",
        "numpy",
        "numba",
        "rl_zoo3",
        "ray",
        "rliable",
        "scipy",
        "pandas",
        "matplotlib",
    ):
        try:
            versions[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            versions[pkg] = "not installed"
    root = Path(__file__).resolve().parent.parent

    def git(*args: str) -> str:
        try:
            return subprocess.run(
                ["git", *args], cwd=root, capture_output=True, text=True, check=False
            ).stdout
        except OSError:
            return ""

    try:
        import psutil

        ram = f"{psutil.virtual_memory().total / 2**30:.1f} GiB"
    except ImportError:
        ram = "unknown"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "ram": ram,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "versions": versions,
        # A run from an exported snapshot (git archive: no .git) names its commit in BENCH_CODE_COMMIT.
        "git_commit": os.environ.get("BENCH_CODE_COMMIT") or git("rev-parse", "HEAD").strip(),
        "git_dirty_paths": [
            ln[3:]
            for ln in git("status", "--porcelain").splitlines()
            if not ln[3:].startswith("benchmarks/results")
        ][:20],
        "loadavg_at_start": list(os.getloadavg()),
    }


def write_results(out: Path, results: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    """Raw data only (CSVs and JSON); everything derived is made from these by benchmarks.report."""
    import pandas as pd

    out.mkdir(parents=True, exist_ok=True)
    episodes_dir = out / "episodes"
    episodes_dir.mkdir(exist_ok=True)
    for stale in episodes_dir.glob("*.csv"):
        stale.unlink()
    results = sorted(results, key=lambda r: r["summary"]["run_id"])
    pd.DataFrame([r["summary"] for r in results]).to_csv(out / "runs.csv", index=False)
    for r in results:
        pd.DataFrame(r["episodes"]).to_csv(episodes_dir / f"{r['summary']['run_id']}.csv", index=False)
    _concat_csv(
        out / "evaluation.csv",
        (r["evaluation"] for r in results),
        ["run_id", "eval_episode", "eval_seed", "failures", "reward", "steer", "collisions"],
        from_rows=True,
    )
    # poses to 0.1 mm and 1e-4 rad: plenty for drawing, half the file
    _concat_csv(
        out / "trajectories.csv",
        (r["trajectory"] for r in results),
        ["run_id", "t", "x", "y", "heading"],
        float_format="%.4f",
    )
    with (out / "specs.json").open("w") as fh:
        json.dump([r["spec"] for r in results], fh, indent=1, default=str)
    with (out / "meta.json").open("w") as fh:
        json.dump(meta, fh, indent=1, default=str)


def _concat_csv(
    path: Path,
    chunks: Iterable[list[dict[str, Any]]],
    columns: list[str],
    float_format: str | None = None,
    from_rows: bool = False,
) -> None:
    """The rows of every chunk as one CSV with ``columns`` (with ``from_rows``, the rows' own keys when
    there are rows: a Gymnasium task's evaluation records its safety counts, not the robot's failures)."""
    import pandas as pd

    rows = [row for chunk in chunks for row in chunk]
    if from_rows and rows:
        columns = list(dict.fromkeys(k for row in rows for k in row))
    pd.DataFrame(rows, columns=columns).to_csv(path, index=False, float_format=float_format)


def _raw_dir(out: Path) -> Path:
    return out / "raw"


def _save_raw(out: Path, result: dict[str, Any]) -> None:
    """Each finished run is saved at once (``raw/<run_id>.json``), so a suite stopped early loses nothing."""
    raw = _raw_dir(out)
    raw.mkdir(parents=True, exist_ok=True)
    tmp = raw / f".{result['summary']['run_id']}.json.tmp"
    tmp.write_text(json.dumps(result, default=float))
    tmp.replace(raw / f"{result['summary']['run_id']}.json")


def load_raw(out: Path) -> dict[str, dict[str, Any]]:
    raw = _raw_dir(out)
    return {p.stem: json.loads(p.read_text()) for p in sorted(raw.glob("*.json"))} if raw.exists() else {}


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
    used); ``algos`` restricts which runs are executed now (the others are not run; with ``resume``
    their saved results still count); ``max_steps`` leaves out, this time, every run of more steps
    (the longest runs, for a session without the time for them); ``envs`` runs now only the runs whose
    first phase is on one of these env ids (e.g. one Gymnasium task while another session runs the rest).
    The report states how many of the
    planned runs are present, and lists the others as not run.
    """
    specs = suite_specs(name) if specs is None else specs
    workers = workers or os.cpu_count() or 1
    out = Path(out) if out is not None else RESULTS_DIR / name
    if not resume and _raw_dir(out).exists():
        for stale in _raw_dir(out).glob("*.json"):
            stale.unlink()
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
        run(todo, workers=workers, progress=progress, sink=lambda r: _save_raw(out, r), **kwargs)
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
    parser = argparse.ArgumentParser(prog="python -m benchmarks.suite", description=__doc__.split("\n\n")[0])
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
    full_argv = ["python", "-m", "benchmarks.suite", *(sys.argv[1:] if argv is None else argv)]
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
