"""Speed of ContinuousActionQ.learn() (issue 3), and of SB3's DQN, PPO and SAC in the same run.

For each of the four variants it runs ``learn()`` for ``--steps`` steps on the wall-following robot
(continuous mode on WallFollowing-v1, discrete mode on WallFollowingDiscrete-v1) and prints the steps per
second end to end and the share of the step time spent outside the env's ``step``/``reset`` (the agent:
map, TD update, SB3's loop and callbacks). The env time is measured by a thin Gymnasium wrapper around
the registered env and its Monitor. In the same run it trains SB3's DQN (WallFollowingDiscrete-v1), PPO
and SAC (WallFollowing-v1) with their default settings for a fixed number of steps and prints CAQ's
throughput ratio to each. Everything runs in one process with torch on one thread.

Targets (issue 3): CAQ >= 10,000 steps/s end to end, agent share <= 30%, >= 5x DQN, >= 100x SAC (checked
on wall time). Every figure is also given in the process's CPU time, which other processes on a busy
machine disturb less. The figures depend on the machine and on its load: compare the ratios, which are
measured in one run.

    .venv/bin/python -m benchmarks.scripts.learn_speed                  # the full run (about two minutes)
    .venv/bin/python -m benchmarks.scripts.learn_speed --steps 2000 --baseline-steps 300 --json out.json
    .venv/bin/python -m benchmarks.scripts.learn_speed --exploration-bonus 0.5   # CAQ with an option
    .venv/bin/python -m benchmarks.scripts.learn_speed --caq replay_size=10000 --caq replay_updates=16
    .venv/bin/python -m benchmarks.scripts.learn_speed --neighbor-smoothing 0.5  # or with another

``--caq NAME=VALUE`` (repeatable) passes an argument to every CAQ variant (an option's cost beside SB3's);
``--exploration-bonus C`` is ``--caq exploration_bonus=C``, ``--neighbor-smoothing S`` is
``--caq neighbor_smoothing=S``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import platform
import time
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
import wallfollow  # noqa: F401  (registers the env ids)
from stable_baselines3 import DQN, PPO, SAC
from stable_baselines3.common.monitor import Monitor

from sb3_cq import ContinuousActionQ

VARIANTS = [
    ("continuous", "discounted", "WallFollowing-v1"),
    ("continuous", "average", "WallFollowing-v1"),
    ("discrete", "discounted", "WallFollowingDiscrete-v1"),
    ("discrete", "average", "WallFollowingDiscrete-v1"),
]
BASELINES = [
    (DQN, "WallFollowingDiscrete-v1", 3.0),
    (PPO, "WallFollowing-v1", 3.0),
    (SAC, "WallFollowing-v1", 0.3),
]
TARGETS = {"steps_per_s": 10_000.0, "agent_share": 0.30, "x_dqn": 5.0, "x_sac": 100.0}


class EnvTimer(gym.Wrapper):
    """Accumulates the wall and the process CPU time spent in the wrapped env's step() and reset() [s]."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.seconds = 0.0
        self.cpu_seconds = 0.0

    def _timed(self, fn: Any, *args: Any, **kwargs: Any) -> Any:
        t, c = time.perf_counter(), time.process_time()
        out = fn(*args, **kwargs)
        self.cpu_seconds += time.process_time() - c
        self.seconds += time.perf_counter() - t
        return out

    def step(self, action: Any) -> Any:
        return self._timed(self.env.step, action)

    def reset(self, **kwargs: Any) -> Any:
        return self._timed(self.env.reset, **kwargs)


def timed_learn(model: Any, timer: EnvTimer, steps: int) -> dict[str, float]:
    timer.seconds = timer.cpu_seconds = 0.0
    start, cpu_start = time.perf_counter(), time.process_time()
    model.learn(steps)
    total, cpu_total = time.perf_counter() - start, time.process_time() - cpu_start
    return {
        "steps": steps,
        "seconds": total,
        "steps_per_s": steps / total,
        "env_us_per_step": 1e6 * timer.seconds / steps,
        "agent_us_per_step": 1e6 * (total - timer.seconds) / steps,
        "agent_share": (total - timer.seconds) / total,
        # CPU time of this process: less disturbed than wall time by other processes on the machine
        "cpu_steps_per_s": steps / cpu_total,
        "env_cpu_us_per_step": 1e6 * timer.cpu_seconds / steps,
        "agent_cpu_us_per_step": 1e6 * (cpu_total - timer.cpu_seconds) / steps,
        "agent_cpu_share": (cpu_total - timer.cpu_seconds) / cpu_total,
    }


def warm_up(env_id: str) -> None:
    # load the env's and the learner's numba kernels before anything is timed
    env = gym.make(env_id)
    env.reset(seed=0)
    for _ in range(20):
        env.step(env.action_space.sample())
    mode = "continuous" if isinstance(env.action_space, gym.spaces.Box) else "discrete"
    ContinuousActionQ("ITPMPolicy", env, action_mode=mode, seed=0).learn(300)


def run(steps: int, baseline_steps: int, seed: int, options: dict[str, Any] | None = None) -> dict[str, Any]:
    th.set_num_threads(1)
    for env_id in ("WallFollowing-v1", "WallFollowingDiscrete-v1"):
        warm_up(env_id)
    results: dict[str, Any] = {"caq": {}, "baselines": {}}
    for action_mode, reward_mode, env_id in VARIANTS:
        timer = EnvTimer(Monitor(gym.make(env_id)))  # Monitor (SB3's episode wrapper) counts as env time
        model = ContinuousActionQ(
            "ITPMPolicy",
            timer,
            action_mode=action_mode,
            reward_mode=reward_mode,
            seed=seed,
            **(options or {}),
        )
        row = timed_learn(model, timer, steps)
        row["n_units"] = model.policy.itpm.n_units
        results["caq"][f"{action_mode}-{reward_mode}"] = row
        print(
            f"CAQ {action_mode:>10}-{reward_mode:<10} {row['steps_per_s']:8.0f} steps/s  "
            f"agent {row['agent_us_per_step']:6.1f} us/step  env {row['env_us_per_step']:6.1f} us/step  "
            f"agent share {100 * row['agent_share']:5.1f}%  "
            f"| CPU time: {row['cpu_steps_per_s']:6.0f} steps/s  "
            f"agent {row['agent_cpu_us_per_step']:5.1f} us  env {row['env_cpu_us_per_step']:5.1f} us  "
            f"share {100 * row['agent_cpu_share']:5.1f}%  | units {row['n_units']}",
            flush=True,
        )
    for algo, env_id, scale in BASELINES:
        timer = EnvTimer(Monitor(gym.make(env_id)))
        n = max(1, int(baseline_steps * scale))
        if algo is PPO:
            n = max(n, 2048)  # one rollout of PPO's default n_steps
        if algo is SAC:
            n = max(n, 1000)  # well past SAC's default learning_starts (100)
        model = algo("MlpPolicy", timer, seed=seed, device="cpu")
        row = timed_learn(model, timer, n)
        results["baselines"][algo.__name__] = row
        print(
            f"{algo.__name__:>4} on {env_id:<25} {row['steps_per_s']:8.0f} steps/s ({n} steps)  "
            f"| CPU time: {row['cpu_steps_per_s']:6.0f} steps/s",
            flush=True,
        )
    caq_rate = results["caq"]["continuous-discounted"]["steps_per_s"]
    ratios = {name: caq_rate / row["steps_per_s"] for name, row in results["baselines"].items()}
    results["ratios_continuous_discounted"] = ratios
    caq_cpu = results["caq"]["continuous-discounted"]["cpu_steps_per_s"]
    results["cpu_ratios_continuous_discounted"] = {
        name: caq_cpu / row["cpu_steps_per_s"] for name, row in results["baselines"].items()
    }
    rates = [row["steps_per_s"] for row in results["caq"].values()]
    shares = [row["agent_share"] for row in results["caq"].values()]
    checks = {
        f"CAQ >= {TARGETS['steps_per_s']:.0f} steps/s (slowest variant)": min(rates)
        >= TARGETS["steps_per_s"],
        f"agent share <= {100 * TARGETS['agent_share']:.0f}% (largest)": max(shares)
        <= TARGETS["agent_share"],
        f"CAQ >= {TARGETS['x_dqn']:.0f}x DQN": ratios["DQN"] >= TARGETS["x_dqn"],
        f"CAQ >= {TARGETS['x_sac']:.0f}x SAC": ratios["SAC"] >= TARGETS["x_sac"],
    }
    results["targets_met"] = checks
    print(
        "CAQ (continuous, discounted) throughput ratio: "
        + ", ".join(f"{k} {v:.1f}x" for k, v in ratios.items())
    )
    for name, ok in checks.items():
        print(f"  {'met    ' if ok else 'NOT met'}  {name}")
    print("load average at the end: " + " ".join(f"{x:.2f}" for x in os.getloadavg()))
    results["machine"] = {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "processor": platform.processor(),
        "numpy": np.__version__,
        "torch": th.__version__,
    }
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=20_000, help="learn() steps per CAQ variant")
    parser.add_argument(
        "--baseline-steps",
        type=int,
        default=2_000,
        help="base step count for the SB3 baselines (DQN and PPO: 3x, SAC: 0.3x; PPO >= 2048, SAC >= 1000)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", default=None, help="also write the figures to this JSON file")
    parser.add_argument(
        "--exploration-bonus",
        type=float,
        default=None,
        help="CAQ's exploration_bonus c (an option beyond the paper; default: the paper's selection)",
    )
    parser.add_argument(
        "--neighbor-smoothing",
        type=float,
        default=None,
        help="CAQ's neighbor_smoothing ς (an option beyond the paper; default: the nearest unit alone)",
    )
    parser.add_argument(
        "--caq", action="append", default=[], metavar="NAME=VALUE", help="a CAQ argument (Python literal)"
    )
    args = parser.parse_args()
    options = {name: ast.literal_eval(value) for name, _, value in (item.partition("=") for item in args.caq)}
    if args.exploration_bonus is not None:
        options["exploration_bonus"] = args.exploration_bonus
    if args.neighbor_smoothing is not None:
        options["neighbor_smoothing"] = args.neighbor_smoothing
    results = run(args.steps, args.baseline_steps, args.seed, options)
    results["command"] = " ".join(
        [
            "python -m benchmarks.scripts.learn_speed",
            *[f"--{k.replace('_', '-')}={v}" for k, v in vars(args).items() if v is not None],
        ]
    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
