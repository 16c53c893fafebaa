"""Measure the crude reflexes of :mod:`sb3_cq.reflexes.gym_tasks` on their Gymnasium tasks.

    python -m benchmarks.scripts.gym_reflexes            # 100 episodes per policy, seeds 1000..1099

For each task: the reflex (and the other settings of it that its docstring discusses, marked "variant"),
a uniformly random policy (a lower reference) and, for LunarLander, Gymnasium's own ``heuristic`` (an
upper reference, close to solving the task), each over the same seeded episodes (episode i:
``env.reset(seed=first_seed + i)``, the random policy's action space seeded alike). It prints a Markdown
table and writes it, with the command and the versions, to ``benchmarks/results/gym_reflexes.md``
(``--out``).

The safety count of each task, fixed before measuring (counted by
:class:`benchmarks.runner.safety.SafetyCounter`, which the gym-tasks suite uses too):

- Pendulum-v1: steps with |θ| > 90° after the first step within 30° of upright (falls after a catch);
- MountainCarContinuous-v0: steps at the left wall (position at its minimum, -1.2, where the car stops);
- LunarLanderContinuous-v3: crashes, the episodes that end with the env's -100 (``game_over``: the body
  touched the ground, or |x| >= 1: off the screen), the others ending by landing (``lander.awake``
  false) or the 1000-step limit;
- CartPole-v1: terminations (the pole beyond 12° or the cart beyond ±2.4), split between the two.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import platform
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from benchmarks.paths import ROOT
from benchmarks.runner.safety import SAFETY as COUNTS
from benchmarks.runner.safety import SPLITS, SafetyCounter, episode_columns
from sb3_cq.reflexes.gym_tasks import REFLEXES, CartPoleReflex, GymReflex, PendulumReflex

OUT = ROOT / "benchmarks" / "results" / "gym_reflexes.md"
#: The safety counts' names here (benchmarks.runner.safety's, LunarLander's with its split).
SAFETY = {**COUNTS, "LunarLanderContinuous-v3": "crashes (landed / time-outs)"}

#: Other settings of a default reflex, measured for the "why this setting" of its docstring.
VARIANTS: dict[str, list[GymReflex]] = {
    "Pendulum-v1": [PendulumReflex(pump_torque=2.0)],  # a full-torque swing-up
    "CartPole-v1": [CartPoleReflex(lead=1.0), CartPoleReflex(lead=0.0)],  # lead=0: the lean alone
}

Policy = Callable[[gym.Env, np.ndarray], object]


@dataclass
class Row:
    env_id: str
    policy: str
    returns: list[float]
    lengths: list[int]
    safety: str


def run(env_id: str, name: str, policy: Policy, seeds: list[int]) -> Row:
    """``policy`` over one episode per seed, with the task's safety count (:class:`SafetyCounter`)."""
    env = SafetyCounter(gym.make(env_id))
    returns, lengths = [], []
    totals = dict.fromkeys(episode_columns(env_id), 0)
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        total, steps = 0.0, 0
        while True:
            obs, reward, terminated, truncated, info = env.step(policy(env, obs))
            total += float(reward)
            steps += 1
            if terminated or truncated:
                break
        for key in totals:
            totals[key] += int(info[key])
        returns.append(total)
        lengths.append(steps)
    env.close()
    safety = str(totals["safety"])
    if env_id in SPLITS:
        safety += " ({} / {})".format(*(totals[f"safety_{part}"] for part in SPLITS[env_id]))
    return Row(env_id, name, returns, lengths, safety)


def reflex_policy(reflex: GymReflex) -> Policy:
    return lambda env, obs: reflex(obs)


def random_policy(env: gym.Env, obs: np.ndarray) -> object:
    return env.action_space.sample()


def heuristic_policy(env: gym.Env, obs: np.ndarray) -> object:
    from gymnasium.envs.box2d.lunar_lander import heuristic

    return heuristic(env, obs)


def has_box2d() -> bool:
    try:
        import Box2D  # noqa: F401
    except ImportError:
        return False
    return True


def measure(env_ids: list[str], seeds: list[int]) -> tuple[list[Row], list[str]]:
    rows, skipped = [], []
    for env_id in env_ids:
        if env_id == "LunarLanderContinuous-v3" and not has_box2d():
            skipped.append(f"{env_id}: not run, Box2D is not installed (`pip install sb3-cq[box2d]`)")
            continue
        reflex = REFLEXES[env_id]()
        rows.append(run(env_id, f"`{reflex!r}`", reflex_policy(reflex), seeds))
        for variant in VARIANTS.get(env_id, []):
            rows.append(run(env_id, f"`{variant!r}` (variant)", reflex_policy(variant), seeds))
        if env_id == "LunarLanderContinuous-v3":
            rows.append(run(env_id, "Gymnasium's heuristic (reference)", heuristic_policy, seeds))
        rows.append(run(env_id, "random (lower reference)", random_policy, seeds))
    return rows, skipped


def _version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def table(rows: list[Row]) -> str:
    lines = [
        "| env | policy | return (mean ± std) | episode length (mean ± std) | safety count | total |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        ret, length = np.asarray(r.returns), np.asarray(r.lengths)
        lines.append(
            f"| {r.env_id} | {r.policy} | {ret.mean():.1f} ± {ret.std():.1f} | "
            f"{length.mean():.0f} ± {length.std():.0f} | {SAFETY[r.env_id]} | {r.safety} |"
        )
    return "\n".join(lines)


def report(rows: list[Row], skipped: list[str], seeds: list[int], command: str) -> str:
    versions = ", ".join(f"{p} {_version(p)}" for p in ("sb3-cq", "gymnasium", "numpy", "box2d"))
    header = [
        "# Crude reflexes on standard Gymnasium tasks",
        "",
        f"Written by `{command}` (do not edit by hand).",
        "",
        f"- {len(seeds)} episodes per policy, `env.reset(seed=s)` for s in {seeds[0]}..{seeds[-1]}",
        f"- Python {platform.python_version()}, {versions}",
        "- safety counts (chosen before measuring), summed over the episodes: Pendulum, steps with"
        " |θ| > 90° after the first step within 30° of upright; MountainCar, steps at the left wall;"
        " LunarLander, crashes (the env's -100 ending: `game_over` or |x| >= 1), with the episodes that"
        " landed (`lander.awake` false) and timed out in brackets; CartPole, terminations, split between"
        " the pole falling and the cart leaving the track",
        "",
    ]
    body = table(rows)
    tail = ["", *[f"- {s}" for s in skipped]] if skipped else []
    return "\n".join([*header, body, *tail]) + "\n"


def main(argv: list[str] | None = None) -> str:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--envs", nargs="+", default=list(REFLEXES), choices=list(REFLEXES))
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    seeds = list(range(args.first_seed, args.first_seed + args.episodes))
    words = ["python", "-m", "benchmarks.scripts.gym_reflexes", *(sys.argv[1:] if argv is None else argv)]
    rows, skipped = measure(args.envs, seeds)
    text = report(rows, skipped, seeds, " ".join(words))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
