"""One benchmark run end to end: build its agent, learn phase by phase, evaluate, return plain data.

A run is described by a :class:`~benchmarks.runner.specs.RunSpec` (plain, picklable data) and executed by
:func:`execute_run`, which returns plain data (lists of dicts of Python numbers), so that the same function
runs in a local process pool or as a Ray task (:mod:`benchmarks.runner.pool`) and gives the same per-seed
results either way.

During learning, an :class:`~benchmarks.runner.recorder.EpisodeRecorder` records every finished training
episode; after learning, the final policy is evaluated deterministically on separate seeds (seeds never
used in training) with ``model.predict(obs, deterministic=True)`` (:mod:`benchmarks.runner.evaluation`).
"""

from __future__ import annotations

import functools
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.runner.agents import Agent, is_gym_task, wallfollow_agent
from benchmarks.runner.evaluation import evaluate
from benchmarks.runner.recorder import EpisodeRecorder, episode_metrics_callback, phase_row
from benchmarks.runner.specs import RunSpec, eval_seeds, spec_to_dict

__all__ = ["build_agent", "code_version", "execute_run"]


def build_agent(spec: RunSpec) -> Agent:
    if is_gym_task(spec.phases[0].env_id):
        from benchmarks.runner.gym_agents import gym_agent

        return gym_agent(spec)
    return wallfollow_agent(spec)


def _itpm_of(model):
    policy = getattr(model, "policy", None)
    return getattr(policy, "itpm", None)


def _mean_degree(itpm) -> float:
    if itpm is None or itpm.n_units == 0:
        return float("nan")
    return 2.0 * len(itpm.edges) / itpm.n_units


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """A short hash of the environment's and the algorithm's source and data files, so that a report
    can tell whether all of its runs used the same code (runs may be collected over several sessions)."""
    import hashlib

    import wallfollow

    import sb3_cq

    h = hashlib.sha256()
    for pkg in (wallfollow, sb3_cq):
        root = Path(pkg.__file__).resolve().parent
        for f in sorted(root.rglob("*")):
            if f.suffix in (".py", ".json", ".yml") and "__pycache__" not in f.parts:
                h.update(str(f.relative_to(root)).encode())
                h.update(f.read_bytes())
    return h.hexdigest()[:12]


def execute_run(spec: RunSpec) -> dict[str, Any]:
    """Run one spec end to end and return plain data:

    ``summary`` (one dict), ``episodes`` (one dict per training episode, all phases), ``evaluation``
    (one dict per evaluation episode), ``trajectory`` (one dict per step of the last training episode,
    when asked: ``t``, the pose ``x``, ``y`` [m], ``heading`` [rad] and ``failure`` (1 on a failure step,
    whose pose is where the robot backed off to))."""
    import torch

    torch.set_num_threads(1)
    version = code_version()  # of the code this process imported (hashed once, at its first run)
    callback_cls = episode_metrics_callback()
    run_t0 = time.perf_counter()
    agent = build_agent(spec)
    model, env = agent.model, agent.env
    episodes: list[dict[str, Any]] = []
    phase_rows: dict[str, Any] = {}
    trajectory: list[tuple[float, float, float]] = []
    failed: list[bool] = []  # per pose of the trajectory: a failure step
    steps_before = 0
    learn_seconds_total = 0.0
    for index, phase in enumerate(spec.phases):
        if index > 0:
            previous, env = env, agent.make_env(phase, index)
            model.set_env(env)
            previous.close()
        recorder = EpisodeRecorder(
            spec.n_envs, phase.name, spec.record_trajectory, agent.columns, agent.monitor_reward
        )
        itpm_ref = model
        recorder.n_units = lambda m=itpm_ref: _itpm_of(m).n_units if _itpm_of(m) is not None else None
        steps_before = int(model.num_timesteps)
        callback = callback_cls(recorder, phase, steps_before, recorder.n_units())
        t0 = time.perf_counter()
        model.learn(phase.steps, callback=callback, reset_num_timesteps=False)
        seconds = time.perf_counter() - t0
        learn_seconds_total += seconds
        phase_rows[phase.name] = phase_row(recorder, int(model.num_timesteps) - steps_before, seconds)
        episodes.extend(recorder.episodes)
        if spec.record_trajectory:
            trajectory = recorder.last_trajectory
            failed = recorder.last_failures
    last = spec.phases[-1]
    evaluation = (
        evaluate(model, last.env_id, eval_seeds(spec), last.env_kwargs, agent.wrapper, agent.columns)
        if spec.eval_episodes
        else []
    )
    env.close()
    itpm = _itpm_of(model)
    summary: dict[str, Any] = {
        "run_id": spec.run_id,
        "algo": spec.algo,
        "group": spec.group,
        "budget": spec.budget,
        "seed": spec.seed,
        "env_id": spec.phases[-1].env_id,
        "n_envs": spec.n_envs,
        "learn_seconds": learn_seconds_total,
        "run_seconds": time.perf_counter() - run_t0,
        "n_units": float(itpm.n_units) if itpm is not None else float("nan"),
        "mean_degree": _mean_degree(itpm),
        "pid": os.getpid(),
        "code_version": version,
    }
    for name, row in phase_rows.items():
        for key, value in row.items():
            summary[f"{name}/{key}"] = value
    if evaluation:
        for key in ("reward", *(c for c, _, _ in agent.columns)):
            summary[f"eval/{key}"] = float(np.mean([e[key] for e in evaluation]))
    return {
        "summary": summary,
        "episodes": [{"run_id": spec.run_id, **e} for e in episodes],
        "evaluation": [{"run_id": spec.run_id, **e} for e in evaluation],
        "trajectory": [
            {"run_id": spec.run_id, "t": t, "x": p[0], "y": p[1], "heading": p[2], "failure": int(f)}
            for t, (p, f) in enumerate(zip(trajectory, failed, strict=True))
        ],
        "spec": spec_to_dict(spec),
    }
