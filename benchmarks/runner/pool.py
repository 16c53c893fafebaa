"""Executing runs: over a local process pool, or as Ray tasks on a cluster, with a progress display.

Both take the runs in the order given (the suite's schedule) and hand every result, as it comes, to a
``sink`` (the suite saves it at once); each run is seeded by its spec, so both give the same per-seed
results.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from benchmarks.paths import ROOT
from benchmarks.runner.execution import execute_run
from benchmarks.runner.specs import RunSpec

__all__ = ["STEP_COST", "Progress", "Sink", "cost", "run_local", "run_ray"]

#: Relative cost of one learning step, for the progress display's time-left estimate and for
#: scheduling the longest runs first (measured roughly on this machine; only the ETA depends on them).
STEP_COST = {
    "reflex": 0.5, "caq": 1.0, "dqn": 12.0, "ppo": 6.0, "sac": 80.0, "td3": 70.0, "residual_sac": 85.0,
}  # fmt: skip


def cost(spec: RunSpec) -> float:
    """A run's expected cost: its steps times its algorithm's :data:`STEP_COST`."""
    return STEP_COST[spec.algo] * spec.total_steps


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


Sink = Callable[[dict[str, Any]], None]


def run_local(
    specs: list[RunSpec], workers: int, progress: bool = True, sink: Sink | None = None
) -> list[dict[str, Any]]:
    """Execute specs over a local process pool (spawned workers, one torch thread each), submitted in
    their order."""
    bar = Progress(specs, progress)
    results: list[dict[str, Any]] = []
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init) as pool:
        pending = {pool.submit(execute_run, s): s for s in specs}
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
    """Execute specs as Ray tasks (1 CPU each, submitted in their order) on the cluster at ``address``;
    ``local`` starts a local instance with ``workers`` CPUs. The ``benchmarks`` package is shipped to the
    workers with ``runtime_env.py_modules``; sb3-cq itself must be installed on every node."""
    import ray

    runtime_env = {
        "py_modules": [str(ROOT / "benchmarks")],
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
        refs = {task.remote(s): s for s in specs}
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
