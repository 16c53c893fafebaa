"""Raw env.step() throughput of the wall-following environment, default (grid) vs ideal sensing.

    python -m benchmarks.scripts.env_speed [--steps 50000] [--env WallFollowing-v1]

Steps the env made by ``gym.make`` (with its TimeLimit, OrderEnforcing and PassiveEnvChecker wrappers)
driven by its own reflex (the action each step is the ``reflex_action`` of the previous info, so the
robot follows the walls as it would under a learner), resetting every 250 steps, on one core. The
whole step is timed: physics, 16 sonars + 16 infrared, grid update, 16 sector distances, reward,
failure/back-off, the reflex and the info dict. Also reported: the time to import wallfollow, make
the env and take its first step in a fresh process, with an empty numba cache (every kernel compiled,
as on a fresh clone; skip with ``--no-cold``) and with the cache filled (every later process).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

FIRST_STEP = """
import time
t0 = time.perf_counter()
import gymnasium as gym
import wallfollow
t1 = time.perf_counter()
env = gym.make({env_id!r})
_, info = env.reset(seed=0)
env.step(info["reflex_action"])
t2 = time.perf_counter()
print(f"{{t1 - t0:.3f}} {{t2 - t1:.3f}}")
"""


def steps_per_second(env_id: str, sensing: str, steps: int, repeats: int) -> tuple[float, float]:
    """Best steps per CPU second and per wall-clock second over ``repeats`` runs of ``steps`` steps.

    CPU time (``time.process_time``) counts only this process's time on its core, so it stays meaningful
    on a machine shared with other jobs; wall-clock time is what a user waits for on an idle machine.
    """
    import gymnasium as gym
    import wallfollow  # noqa: F401  (registers the ids)

    env = gym.make(env_id, sensing=sensing)
    _, info = env.reset(seed=0)
    for _ in range(500):  # warm up (compiles nothing: the kernels are cached, but fills caches)
        _, _, _, truncated, info = env.step(info["reflex_action"])
        if truncated:
            _, info = env.reset()
    cpu, wall = [], []
    for r in range(repeats):
        _, info = env.reset(seed=r)
        t = time.perf_counter()
        c = time.process_time()
        for _ in range(steps):
            _, _, _, truncated, info = env.step(info["reflex_action"])
            if truncated:
                _, info = env.reset()
        cpu.append(steps / (time.process_time() - c))
        wall.append(steps / (time.perf_counter() - t))
    return max(cpu), max(wall)


def first_step_seconds(env_id: str, cache_dir: str | None = None) -> tuple[float, float, float]:
    """(import, make + reset + first step, CPU time of the whole child) [s] in a fresh interpreter;
    with ``cache_dir`` an empty numba cache, so every kernel is compiled."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(
        [sys.executable, "-c", FIRST_STEP.format(env_id=env_id)],
        check=True,
        capture_output=True,
        text=True,
        env=env,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    imp, first = out.stdout.split()
    return float(imp), float(first), cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="WallFollowing-v1")
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-cold", action="store_true", help="skip the empty-cache (compile) measurement")
    args = parser.parse_args()
    print(f"env {args.env}, {args.steps} steps x {args.repeats} runs, one process (one core)")
    if not args.no_cold:
        with tempfile.TemporaryDirectory() as empty:
            imp, first, cpu = first_step_seconds(args.env, cache_dir=empty)
        print(
            f"fresh process, empty numba cache: import {imp:.2f} s, make + reset + first step {first:.2f} s "
            f"(compiling; {cpu:.1f} s of CPU in all)"
        )
    first_step_seconds(args.env)  # make sure the numba cache is filled
    imp, first, cpu = first_step_seconds(args.env)
    print(
        f"fresh process, numba cache filled: import wallfollow {imp:.2f} s, make + reset + first step "
        f"{first:.2f} s ({cpu:.1f} s of CPU in all)"
    )
    print(f"load average before: {' '.join(f'{x:.1f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    print("| sensing | steps per CPU second | µs of CPU per step | steps per wall-clock second |")
    print("|---|---|---|---|")
    results = {}
    for sensing in ("grid", "ideal"):
        cpu, wall = steps_per_second(args.env, sensing, args.steps, args.repeats)
        results[sensing] = cpu
        print(f"| {sensing} | {cpu:,.0f} | {1e6 / cpu:.1f} | {wall:,.0f} |")
    print(f"grid sensing costs {results['ideal'] / results['grid']:.2f} x ideal sensing (CPU time ratio)")


if __name__ == "__main__":
    main()
