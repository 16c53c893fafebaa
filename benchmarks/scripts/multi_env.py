"""Several robots, one map: CAQ with n_envs = 1, 2, 4, 8 (DummyVecEnv and SubprocVecEnv).

    python -m benchmarks.scripts.multi_env [--steps 20000] [--seed 0] [--out benchmarks/results/multi_env.md]

For WallFollowing-v1 and MountainCarContinuous-v0, each with CAQ's shipped tuned settings (``-conf tuned``:
on MountainCar the residual form, CAQ on ``sb3_cq.ResidualReflexWrapper``, through ``sb3_cq.zoo.wrap_env``;
a first run of this benchmark used the paper form there, k_r = 0.1 of the bounds, and met a map that
stayed at one unit with n_envs = 2: the car came to rest inside one receptive field), learns
``--steps`` env steps in all with each n_envs and VecEnv class,
and reports: throughput (env steps per wall-clock second), the final performance (mean return of the
last 5 finished episodes per env, i.e. 5·n episodes), sample efficiency (env steps until the running
mean of the last 5·n episodes first reaches the 1-env run's final performance) and the wall-clock time
to get there. The machine's load average is printed beside the figures: compare them as ratios.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.paths import RESULTS

TASKS = ("wallfollow:WallFollowing-v1", "MountainCarContinuous-v0")
N_ENVS = (1, 2, 4, 8)


def settings(env_id: str) -> dict[str, Any]:
    from sb3_cq.zoo import hyperparameters

    kw = hyperparameters("caq", env_id.split(":")[-1], conf="tuned")
    kw.pop("policy", None)
    return kw


def run(env_id: str, n_envs: int, subproc: bool, steps: int, seed: int) -> dict[str, Any]:
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from sb3_cq import ContinuousActionQ

    episodes: list[tuple[int, float, float]] = []  # (env steps, return, wall [s])

    class Record(BaseCallback):
        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()

        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                if "episode" in info:
                    wall = time.perf_counter() - self.t0
                    episodes.append((self.num_timesteps, float(info["episode"]["r"]), wall))
            return True

    vec_cls = SubprocVecEnv if subproc else DummyVecEnv
    from sb3_cq.zoo import wrap_env

    # the tuned entry's env_wrapper (the residual form on MountainCar), as the zoo applies it
    wrap = {"algo": "caq", "env_id": env_id.split(":")[-1], "conf": "tuned"}
    env = make_vec_env(env_id, n_envs=n_envs, seed=seed, vec_env_cls=vec_cls, wrapper_class=wrap_env,
                       wrapper_kwargs=wrap)  # fmt: skip
    model = ContinuousActionQ("ITPMPolicy", env, seed=seed, **settings(env_id))
    t0 = time.perf_counter()
    model.learn(steps, callback=Record())
    wall = time.perf_counter() - t0
    env.close()
    window = 5 * n_envs
    returns = np.array([r for _, r, _ in episodes])
    return {
        "episodes": episodes,
        "final": float(returns[-window:].mean()) if len(returns) else float("nan"),
        "throughput": steps / wall,
        "window": window,
        "units": model.policy.itpm.n_units,
    }


def reach(result: dict[str, Any], target: float) -> tuple[float, float]:
    """(env steps, wall [s]) when the running mean of the last ``window`` episodes first reaches target."""
    eps, w = result["episodes"], result["window"]
    for i in range(w, len(eps) + 1):
        if np.mean([r for _, r, _ in eps[i - w : i]]) >= target:
            return float(eps[i - 1][0]), float(eps[i - 1][2])
    return float("nan"), float("nan")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS / "multi_env.md")
    args = parser.parse_args(argv)
    lines = [
        "# Several robots, one map",
        "",
        f"Written by `python -m benchmarks.scripts.multi_env --steps {args.steps} --seed {args.seed}`; load "
        f"average at the start {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (wall-clock figures are "
        "only comparable as ratios within this table).",
        "",
        "| task | n_envs | VecEnv | env steps / s | final return (last 5 per env) | units | env steps to the "
        "1-env final | wall-clock [s] to it |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for env_id in TASKS:
        base = None
        for n in N_ENVS:
            for subproc in (False, True):
                if n == 1 and subproc:
                    continue
                result = run(env_id, n, subproc, args.steps, args.seed)
                if base is None:
                    base = result
                steps_to, wall_to = reach(result, base["final"])
                lines.append(
                    f"| {env_id.split(':')[-1]} | {n} | {'Subproc' if subproc else 'Dummy'} "
                    f"| {result['throughput']:,.0f} | {result['final']:.2f} | {result['units']} "
                    f"| {steps_to:,.0f} | {wall_to:.1f} |"
                )
                print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
