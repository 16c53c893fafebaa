"""learn()'s agent share against an earlier revision's, with the same env code (issue 19's throughput check).

``learn_speed`` gives learn()'s throughput as a ratio to the env stepped alone in the same run. Compared
across revisions, that ratio also moves when the env itself got faster or slower, which says nothing of
the agent (the map, the TD update, SB3's loop and callbacks). This script holds the env fixed: it extracts
``--rev`` (``git archive``) into a temporary folder and times, alternately in fresh processes, that
revision's ``sb3_cq`` and this checkout's ``sb3_cq``, both on the wall-following env **of that revision**
(its ``envs/``, which then imported nothing of ``sb3_cq``; a revision whose env does is compared only when
its ``envs/`` is this checkout's, text for text, so that each side's env is the same code, and is refused
otherwise). Each process warms the kernels, then runs ``learn()`` for ``--steps`` steps in
two variants (continuous-discounted on WallFollowing-v1, discrete-average on WallFollowingDiscrete-v1)
with the env timed by a thin wrapper, and prints the agent's share of the process CPU time and of the wall
time. The summary gives each side's median over ``--rounds`` alternations: a lower agent share means a
higher throughput ratio to the env, since learn()'s steps/s over the env's alone is 1 - share.

    .venv/bin/python -m benchmarks.scripts.speed_against --rev 12d140d --steps 10000 --rounds 3
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: what each timed process runs (the same text for both revisions: it imports only their public API)
MEASURE = r"""
import json, sys, time
import gymnasium as gym
import wallfollow  # noqa: F401
from stable_baselines3.common.monitor import Monitor
from sb3_cq import ContinuousActionQ

class EnvTimer(gym.Wrapper):
    def __init__(self, env):
        super().__init__(env)
        self.cpu = self.wall = 0.0
    def _timed(self, fn, *args, **kwargs):
        t, c = time.perf_counter(), time.process_time()
        out = fn(*args, **kwargs)
        self.cpu += time.process_time() - c
        self.wall += time.perf_counter() - t
        return out
    def step(self, action):
        return self._timed(self.env.step, action)
    def reset(self, **kwargs):
        return self._timed(self.env.reset, **kwargs)

steps = int(sys.argv[1])
variants = [
    ("continuous", "discounted", "WallFollowing-v1"),
    ("discrete", "average", "WallFollowingDiscrete-v1"),
]
for mode, _, env_id in variants:  # the kernels compiled (or loaded) before anything is timed
    ContinuousActionQ("ITPMPolicy", gym.make(env_id), action_mode=mode, seed=0).learn(300)
rows = {}
for mode, reward_mode, env_id in variants:
    timer = EnvTimer(Monitor(gym.make(env_id)))
    model = ContinuousActionQ("ITPMPolicy", timer, action_mode=mode, reward_mode=reward_mode, seed=0)
    t, c = time.perf_counter(), time.process_time()
    model.learn(steps)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    rows[f"{mode}-{reward_mode}"] = {
        "cpu_share": (cpu - timer.cpu) / cpu,
        "wall_share": (wall - timer.wall) / wall,
        "agent_cpu_us": 1e6 * (cpu - timer.cpu) / steps,
        "env_cpu_us": 1e6 * timer.cpu / steps,
        "steps_per_s": steps / wall,
    }
print(json.dumps(rows))
"""


def extract(rev: str, into: Path) -> None:
    """``rev``'s sb3_cq/ and envs/ written under ``into`` (``git archive``, no worktree left behind).

    :raises SystemExit: if ``rev`` is not a revision of this repository, or its env imports sb3_cq and is
        not this checkout's env exactly
    """
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", "--format=tar", rev, "sb3_cq", "envs"], capture_output=True
    )
    if archive.returncode != 0:
        raise SystemExit(f"speed_against: git archive {rev!r} failed: {archive.stderr.decode().strip()}")
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(into, filter="data")
    same = subprocess.run(["git", "-C", str(ROOT), "diff", "--quiet", rev, "--", "envs"]).returncode == 0
    for path in (into / "envs").rglob("*.py"):
        if not same and ("import sb3_cq" in path.read_text() or "from sb3_cq" in path.read_text()):
            raise SystemExit(
                f"speed_against: {rev}'s env imports sb3_cq ({path.relative_to(into)}) and differs from this"
                " checkout's: it cannot run beside this checkout's sb3_cq, so the env cannot be held fixed"
            )


def measure(sb3_cq_root: Path, envs_root: Path, steps: int) -> dict[str, dict[str, float]]:
    """One fresh process timing ``sb3_cq_root``'s learner on ``envs_root``'s env (``MEASURE``)."""
    env = dict(os.environ, PYTHONPATH=f"{sb3_cq_root}{os.pathsep}{envs_root}")
    out = subprocess.run(
        [sys.executable, "-c", MEASURE, str(steps)],
        env=env,
        cwd=sb3_cq_root,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def summary(rounds: dict[str, list[dict[str, dict[str, float]]]]) -> list[str]:
    """Each side's median, per variant, of the agent's CPU and wall shares, agent µs and steps/s."""
    lines = []
    for variant in rounds["then"][0]:
        for side, runs in rounds.items():
            med = {key: statistics.median(run[variant][key] for run in runs) for key in runs[0][variant]}
            lines.append(
                f"{variant:<22} {side:<5} agent share CPU {100 * med['cpu_share']:5.1f}%"
                f"  wall {100 * med['wall_share']:5.1f}%  agent {med['agent_cpu_us']:5.1f} us/step"
                f"  env {med['env_cpu_us']:5.1f} us/step  learn() {med['steps_per_s']:6.0f} steps/s"
            )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rev", default="12d140d", help="the earlier revision (default: issue 19's base)")
    parser.add_argument("--steps", type=int, default=10_000, help="learn() steps per variant and run")
    parser.add_argument("--rounds", type=int, default=3, help="alternations of the two sides")
    args = parser.parse_args()
    if args.steps < 1 or args.rounds < 1:
        parser.error("--steps and --rounds must be positive integers")
    with tempfile.TemporaryDirectory(prefix="speed_against-") as tmp:
        then = Path(tmp)
        extract(args.rev, then)
        rounds: dict[str, list[dict[str, dict[str, float]]]] = {"then": [], "now": []}
        for k in range(args.rounds):
            for side, root in (("then", then), ("now", ROOT)):
                rounds[side].append(measure(root, then / "envs", args.steps))
                row = rounds[side][-1]
                shares = "  ".join(f"{v} {100 * r['cpu_share']:5.1f}%" for v, r in row.items())
                print(f"round {k + 1} {side:<5} agent share (CPU): {shares}", flush=True)
    print(f"env code of {args.rev} on both sides; medians over {args.rounds} rounds of {args.steps} steps:")
    print("\n".join(summary(rounds)))
    print("load average at the end: " + " ".join(f"{x:.2f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
