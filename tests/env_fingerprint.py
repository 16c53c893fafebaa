"""SHA-256 of seeded rollouts of every registered wallfollow id: the behaviour check of a change to the
environment that must not change behaviour (a refactoring of its kernels, a speed-up).

    PYTHONPATH=.:envs python tests/env_fingerprint.py [--steps 500]

One line per id x sensing ("grid", "ideal") x policy ("reflex": the action is the previous info's
``reflex_action``; "random": the action space sampled with the rollout's seed), each the digest of
every step's observation, reward, termination flags and info, and of the env's state after the step
(pose, occupancy grid, grid origin, sonar and infrared readings, sector distances, tactile switches),
with the episode's failure and collision counts beside it so that one sees the back-off and contact
paths were taken. Run it before and after; the lines must be equal.
"""

from __future__ import annotations

import argparse
import hashlib
import warnings
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np
import wallfollow

POLICIES = ("reflex", "random")
SENSING = ("grid", "ideal")
#: The env's state after each step that enters the digest (attributes of ``env.unwrapped``).
STATE = ("pose", "grid", "grid_origin", "sonar", "infrared", "sector_distances", "tactile")


def _bytes(value: Any) -> bytes:
    """An exact byte form of an info value, an observation or a state array."""
    if isinstance(value, np.ndarray):
        return value.dtype.str.encode() + repr(value.shape).encode() + value.tobytes()
    if isinstance(value, tuple):
        return b"(" + b",".join(_bytes(v) for v in value) + b")"
    return f"{type(value).__name__}:{value!r}".encode()  # repr of a float is exact (round-trips)


def rollout_records(env_id: str, sensing: str, policy: str, steps: int, seed: int = 0) -> Iterator[bytes]:
    """The byte records of a seeded rollout: the reset, then one per step (resetting after truncation).

    :param env_id: a registered wallfollow id
    :param sensing: the env's ``sensing`` argument
    :param policy: ``"reflex"`` or ``"random"`` (see the module docstring)
    :param steps: control steps
    :param seed: seeds the first reset and the action space
    """
    env = gym.make(env_id, sensing=sensing)
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    base = env.unwrapped

    def record(*items: Any) -> bytes:
        parts = [_bytes(item) for item in items]
        parts += [k.encode() + b"=" + _bytes(info[k]) for k in sorted(info)]
        parts += [name.encode() + b"=" + _bytes(getattr(base, name)) for name in STATE]
        return b"|".join(parts)

    yield record(obs)
    for _ in range(steps):
        action = info["reflex_action"] if policy == "reflex" else env.action_space.sample()
        obs, reward, terminated, truncated, info = env.step(action)
        yield record(obs, reward, terminated, truncated)
        if terminated or truncated:
            obs, info = env.reset()
            yield record(obs)
    env.close()


def digest(records: Iterator[bytes]) -> str:
    """The SHA-256 of a rollout's records, each length-prefixed (no two rollouts share a byte stream)."""
    h = hashlib.sha256()
    for rec in records:
        h.update(len(rec).to_bytes(8, "little"))
        h.update(rec)
    return h.hexdigest()


def fingerprint(env_id: str, sensing: str, policy: str, steps: int, seed: int = 0) -> tuple[str, int, int]:
    """(digest, failures, collisions over the rollout) of :func:`rollout_records`."""
    failures = collisions = 0

    def counted() -> Iterator[bytes]:
        nonlocal failures, collisions
        for rec in rollout_records(env_id, sensing, policy, steps, seed):
            failures += b"|failure=bool:True|" in rec
            collisions += b"|collision=bool:True|" in rec
            yield rec

    return digest(counted()), failures, collisions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=500)
    args = parser.parse_args()
    warnings.filterwarnings("ignore", message=".*is out of date")  # the -v0 ids are in on purpose
    for env_id in (*wallfollow.ENV_IDS, *wallfollow.LEGACY_ENV_IDS):
        for sensing in SENSING:
            for policy in POLICIES:
                sha, failures, collisions = fingerprint(env_id, sensing, policy, args.steps)
                print(f"{env_id} {sensing} {policy} failures={failures} collisions={collisions} {sha}")


if __name__ == "__main__":
    main()
