"""Growth: steps/s of ContinuousActionQ.learn() against the number of units, when every step inserts one.

The map inserts a unit whenever the observation falls outside every unit's receptive field (section 2.2
of the paper), and never removes one. ``FarApartEnv`` makes that happen at every step: its observations
are uniform in [0, 1]^16, where two points lie about 1.6 apart against a receptive field k_r = 0.2, so
with ``max_units=None`` the map holds one unit per step. Finding the nearest unit is a linear scan over
the units (ITPM, section 2.2), so the cost of a step grows with the map and steps/s falls as 1 / units.
``max_units=N`` is the remedy: once N units exist none is inserted any more (the nearest one is reused,
with a warning), and steps/s stays where it was at N units.

It prints a table: after each reported step count, the units and the steps/s (wall and process CPU time)
over the last ``--window`` steps, uncapped and with ``max_units=--max-units``. Not a test: the figures
depend on the machine and its load.

    nice -n 10 .venv/bin/python -m benchmarks.scripts.growth | tee benchmarks/results/growth.txt
    .venv/bin/python -m benchmarks.scripts.growth --steps 5000 --report 1000,5000 --max-units 1000   # quick
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import warnings
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

OBS_DIM = 16  # as the wall-following robot's observation
DEFAULT_REPORT = (1_000, 2_000, 5_000, 10_000, 20_000, 50_000)


class FarApartEnv(gym.Env):
    """Observations uniform in [0, 1]^16 (from ``np_random``), reward 0, no failures, no end: inputs that
    (almost) never fall inside a receptive field of k_r = 0.2."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(self) -> None:
        self.observation_space = spaces.Box(0.0, 1.0, (OBS_DIM,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)

    def _obs(self) -> np.ndarray:
        return self.np_random.random(OBS_DIM).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        return self._obs(), {}

    def step(self, action: Any):
        return self._obs(), 0.0, False, False, {"failure": False}


def make_model(max_units: int | None, seed: int) -> Any:
    """A ContinuousActionQ on FarApartEnv with the paper's settings (Table 1) and no reflex."""
    from sb3_cq import ContinuousActionQ

    return ContinuousActionQ("ITPMPolicy", FarApartEnv(), reflex="none", max_units=max_units, seed=seed)


def measure(max_units: int | None, steps: int, window: int, seed: int) -> list[dict[str, float]]:
    """Learn ``steps`` steps in windows of ``window``; after each window: the step count, the units and
    the steps/s over that window (wall and process CPU time)."""
    model = make_model(max_units, seed)
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # max_units reached: said once, expected here
        done = 0
        while done < steps:
            n = min(window, steps - done)
            wall, cpu = time.perf_counter(), time.process_time()
            model.learn(n, reset_num_timesteps=done == 0)
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            done += n
            rows.append(
                {
                    "steps": done,
                    "units": model.policy.itpm.n_units,
                    "steps_per_s": n / wall,
                    "cpu_steps_per_s": n / max(cpu, 1e-9),
                }
            )
    return rows


def table(
    uncapped: list[dict[str, float]], capped: list[dict[str, float]], report: list[int], cap: int
) -> str:
    """The Markdown table of the rows at the reported step counts."""
    by_step = {row["steps"]: row for row in uncapped}
    capped_by_step = {row["steps"]: row for row in capped}
    lines = [
        f"| steps | units (max_units=None) | steps/s | CPU steps/s | units (max_units={cap:,}) | steps/s |"
        " CPU steps/s |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for step in report:
        a, b = by_step.get(step), capped_by_step.get(step)
        if a is None or b is None:
            continue
        lines.append(
            f"| {step:,} | {a['units']:,} | {a['steps_per_s']:,.0f} | {a['cpu_steps_per_s']:,.0f} |"
            f" {b['units']:,} | {b['steps_per_s']:,.0f} | {b['cpu_steps_per_s']:,.0f} |"
        )
    return "\n".join(lines)


def summary(
    uncapped: list[dict[str, float]], capped: list[dict[str, float]], report: list[int], cap: int
) -> str:
    """How CPU steps/s changed between the first and the last reported step counts, against the units."""
    by_step = {row["steps"]: row for row in uncapped}
    capped_by_step = {row["steps"]: row for row in capped}
    first, last = by_step[report[0]], by_step[report[-1]]
    capped_last = capped_by_step[report[-1]]
    fell = first["cpu_steps_per_s"] / last["cpu_steps_per_s"]
    kept = capped_last["cpu_steps_per_s"] / last["cpu_steps_per_s"]
    return (
        f"\nUncapped: {last['units']:,} units after {last['steps']:,} steps"
        f" ({last['units'] / last['steps']:.3f} per step); from {first['units']:,} to {last['units']:,} units"
        f" ({last['units'] / first['units']:.1f}x) CPU steps/s fell {fell:.1f}x (a fixed cost per step plus a"
        " nearest-unit search linear in the units).\n"
        f"max_units={cap:,}: {capped_last['units']:,} units and {capped_last['cpu_steps_per_s']:,.0f} CPU"
        f" steps/s at {report[-1]:,} steps, {kept:.1f}x the uncapped map's."
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=max(DEFAULT_REPORT))
    parser.add_argument("--window", type=int, default=1_000, help="steps per measurement")
    parser.add_argument("--max-units", type=int, default=2_000, help="the capped run's max_units")
    parser.add_argument(
        "--report",
        default=",".join(str(n) for n in DEFAULT_REPORT),
        help="comma-separated step counts to report (multiples of --window)",
    )
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    report = sorted({int(n) for n in args.report.split(",") if int(n) <= args.steps})
    if args.steps <= 0 or args.window <= 0 or args.max_units <= 0:
        parser.error("--steps, --window and --max-units must be positive")
    if any(n % args.window for n in report):
        parser.error("every --report step count must be a multiple of --window")

    import stable_baselines3

    import sb3_cq
    from benchmarks.paths import git_revision

    print(f"# {' '.join([os.path.basename(sys.executable), *sys.argv])}")
    print(
        f"# sb3_cq {sb3_cq.__version__}, stable-baselines3 {stable_baselines3.__version__}, numpy"
        f" {np.__version__}, Python {platform.python_version()}, {platform.processor() or platform.machine()}"
        f", {os.cpu_count()} cores (shared with other jobs: steps/s is indicative)"
    )
    print(
        f"# FarApartEnv (uniform in [0, 1]^{OBS_DIM}), Table 1 settings, reflex='none', seed={args.seed},"
        f" steps/s over the last {args.window:,} steps, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
    )
    print(f"# git {git_revision()}")
    measure(None, args.window, args.window, args.seed)  # warm-up: the compiled kernels, outside the figures
    uncapped = measure(None, args.steps, args.window, args.seed)
    capped = measure(args.max_units, args.steps, args.window, args.seed)
    print(table(uncapped, capped, report, args.max_units))
    print(summary(uncapped, capped, report, args.max_units))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
