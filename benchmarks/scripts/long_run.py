"""Long run: 1,000,000 learning steps of ContinuousActionQ on WallFollowing-v1, watched for growth.

Every ``--report-every`` steps it prints the number of units and edges of the map, the process's resident
memory (RSS), the steps per second over the last interval, and whether every Q-value is finite. At the end
it says whether the unit count saturated (it grew by less than ``--saturation`` over the last quarter of
the run), how much the RSS grew over the second half, and whether any NaN/inf appeared.

    nice -n 10 .venv/bin/python -m benchmarks.scripts.long_run | tee benchmarks/results/long_run.txt

Options: ``--steps``, ``--report-every``, ``--env``, ``--seed``, ``--max-units`` (cap the map; default
none, so the run shows whether the map saturates by itself), ``--action-mode``, ``--reward-mode``.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import warnings

import numpy as np
import psutil

from benchmarks.paths import git_revision


def _rss_mib() -> float:
    return psutil.Process(os.getpid()).memory_info().rss / 2**20


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--report-every", type=int, default=50_000)
    parser.add_argument("--env", default="WallFollowing-v1")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-units", type=int, default=None)
    parser.add_argument("--action-mode", default="continuous", choices=["continuous", "discrete"])
    parser.add_argument("--reward-mode", default="discounted", choices=["discounted", "average"])
    parser.add_argument(
        "--saturation", type=float, default=0.05, help="max relative unit growth over the last quarter"
    )
    args = parser.parse_args(argv)
    if args.steps <= 0 or args.report_every <= 0:
        parser.error("--steps and --report-every must be positive")

    import gymnasium as gym
    import stable_baselines3
    import torch
    import wallfollow  # noqa: F401  (registers the env ids)

    import sb3_cq
    from sb3_cq import ContinuousActionQ

    print(f"# {' '.join([os.path.basename(sys.executable), *sys.argv])}")
    print(
        f"# sb3_cq {sb3_cq.__version__}, stable-baselines3 {stable_baselines3.__version__}, gymnasium"
        f" {gym.__version__}, numpy {np.__version__}, torch {torch.__version__}, Python"
        f" {platform.python_version()}, {platform.processor() or platform.machine()}, {os.cpu_count()} cores"
        f" (shared with other jobs: steps/s is indicative)"
    )
    print(
        f"# {args.env}, action_mode={args.action_mode}, reward_mode={args.reward_mode}, seed={args.seed},"
        f" max_units={args.max_units}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
    )
    print(f"# git {git_revision()}")
    model = ContinuousActionQ(
        "ITPMPolicy",
        args.env,
        action_mode=args.action_mode,
        reward_mode=args.reward_mode,
        max_units=args.max_units,
        seed=args.seed,
    )
    itpm = model.policy.itpm
    from stable_baselines3.common.callbacks import BaseCallback

    class FailureCounter(BaseCallback):
        """Failures (each one inserts a unit, section 2.3) and episodes seen since the last report."""

        def __init__(self) -> None:
            super().__init__()
            self.failures = self.episodes = 0

        def _on_step(self) -> bool:
            self.failures += bool(self.locals["infos"][0].get("failure", False))
            self.episodes += int(self.locals["dones"][0])
            return True

    counter = FailureCounter()
    print(
        "# new: units inserted in the interval; failures: failure steps in the interval (each inserts a unit"
        " while the map is not full, section 2.3); fail/ep: failures per episode"
    )
    print(
        f"{'steps':>9} {'units':>6} {'new':>5} {'failures':>8} {'fail/ep':>7} {'edges':>7} {'degree':>6}"
        f" {'RSS MiB':>8} {'steps/s':>8} {'max|Q|':>8} finite"
    )
    rows: list[tuple[int, int, int, float]] = []
    all_finite = True
    done = 0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        while done < args.steps:
            chunk = min(args.report_every, args.steps - done)
            units_before, counter.failures, counter.episodes = itpm.n_units, 0, 0
            start = time.perf_counter()
            model.learn(chunk, callback=counter, reset_num_timesteps=done == 0)
            elapsed = time.perf_counter() - start
            done += chunk
            q = itpm.q_values
            finite = bool(np.isfinite(q).all() and np.isfinite(itpm.positions).all())
            all_finite &= finite
            rss = _rss_mib()
            rows.append((done, itpm.n_units, itpm.n_edges, rss))
            new_units = itpm.n_units - units_before
            per_episode = counter.failures / max(counter.episodes, 1)
            print(
                f"{done:>9,} {itpm.n_units:>6} {new_units:>5} {counter.failures:>8} {per_episode:>7.2f}"
                f" {itpm.n_edges:>7} {itpm.mean_degree:>6.2f} {rss:>8.1f}"
                f" {chunk / elapsed:>8.0f} {float(np.abs(q).max()) if len(q) else 0.0:>8.3f} {finite}",
                flush=True,
            )
    for warning in {str(w.message) for w in caught}:
        print(f"# warning: {warning}")

    quarter = [r for r in rows if r[0] >= 0.75 * args.steps] or rows[-1:]
    units_start, units_end = quarter[0][1], rows[-1][1]
    growth = (units_end - units_start) / max(units_start, 1)
    half = [r for r in rows if r[0] >= 0.5 * args.steps] or rows[-1:]
    rss_growth = rows[-1][3] - half[0][3]
    saturated = growth <= args.saturation
    print(
        f"# units over the last quarter: {units_start} -> {units_end} (+{100 * growth:.1f}%):"
        f" {'saturated' if saturated else 'NOT saturated'} (threshold {100 * args.saturation:.0f}%)"
    )
    print(f"# RSS over the second half: {half[0][3]:.1f} -> {rows[-1][3]:.1f} MiB ({rss_growth:+.1f} MiB)")
    print(f"# every Q-value and position finite at every report: {all_finite}")
    return 0 if all_finite else 1


if __name__ == "__main__":
    raise SystemExit(main())
