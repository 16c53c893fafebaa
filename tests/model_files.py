"""Shared helpers of the model-file tests (tests/test_serialization.py, tests/test_caq_model_files.py):
a user's own reflex class registered as safe, a payload that proves unpickling ran, an example file, and
hand-built or half-written files."""

from __future__ import annotations

import base64
import errno
import hashlib
import json
import zipfile

import cloudpickle
import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.utils import FloatSchedule

from sb3_cq.serialization import FORMAT_ENTRY, register_safe_class, write_model_file

__all__ = [
    "MarkerPayload",
    "StepReflex",
    "UnregisteredReflex",
    "example",
    "fail_on_second_entry",
    "pickled_entry",
    "rewrite",
    "rng_after_draws",
]


class StepReflex:
    """A reflex-like class with get_params(), registered as safe (a user's own reflex)."""

    def __init__(self, threshold: float = 0.5, actions: tuple[int, int] = (0, 4)) -> None:
        self.threshold = threshold
        self.actions = tuple(actions)

    def get_params(self) -> dict:
        return {"threshold": self.threshold, "actions": list(self.actions)}

    def __call__(self, obs: np.ndarray) -> int:
        return self.actions[int(np.max(obs) > self.threshold)]


class UnregisteredReflex(StepReflex):
    """Same, but never registered: load must refuse it."""


register_safe_class(StepReflex)


class MarkerPayload:
    """Unpickling this creates a marker file: proof that code from the file ran."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __reduce__(self):
        return (open, (self.path, "w"))


def rng_after_draws(kind: str):
    rng = np.random.default_rng(3) if kind == "generator" else np.random.RandomState(3)
    rng.random(7)
    return rng


def example(tmp_path, name="model.zip"):
    data = {
        "observation_space": gym.spaces.Box(0.0, 1.0, (16,), np.float32),
        "action_space": gym.spaces.Box(-1.0, 1.0, (1,), np.float32),
        "learning_rate": 0.1,
        "lr_schedule": FloatSchedule(0.1),
        "_last_obs": np.full((1, 16), 0.5, np.float32),
        "rng": rng_after_draws("generator"),
        "reflex": StepReflex(),
        "num_timesteps": 500,
    }
    params = {"policy": {"positions": th.rand(9, 16, dtype=th.float64), "n": th.tensor(9)}}
    path = tmp_path / name
    write_model_file(path, data, params, {"rho": th.tensor(0.25)})
    return path, data, params


def rewrite(path, mutate):
    """Rewrite a model file with mutate(entries) applied and a consistent manifest (a hand-built file)."""
    with zipfile.ZipFile(path) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    mutate(entries)
    manifest = json.loads(entries[FORMAT_ENTRY])
    manifest["sha256"] = {n: hashlib.sha256(b).hexdigest() for n, b in entries.items() if n != FORMAT_ENTRY}
    entries[FORMAT_ENTRY] = json.dumps(manifest).encode()
    with zipfile.ZipFile(path, "w") as archive:
        for name, blob in entries.items():
            archive.writestr(name, blob)


def fail_on_second_entry(monkeypatch):
    original = zipfile.ZipFile.writestr
    calls = {"n": 0}

    def writestr(self, name, blob, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 2:
            original(self, name, blob[: len(blob) // 2], *args, **kwargs)
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(self, name, blob, *args, **kwargs)

    monkeypatch.setattr(zipfile.ZipFile, "writestr", writestr)


def pickled_entry(obj) -> dict:
    return {":type:": str(type(obj)), ":serialized:": base64.b64encode(cloudpickle.dumps(obj)).decode()}


def resumed_with_two_envs(tmp_path, arrays=("positions", "q_values", "traces"), **options):
    """A two-env model with ``options`` learnt 600 steps straight, and one learnt 300, saved, loaded and
    learnt 300 more: asserts the named map arrays are equal; returns (straight, half, resumed)."""
    from stable_baselines3.common.env_util import make_vec_env

    from sb3_cq import ContinuousActionQ

    def model() -> ContinuousActionQ:
        return ContinuousActionQ(
            "ITPMPolicy", make_vec_env("WallFollowing-v1", n_envs=2, seed=0), seed=0, **options
        )

    straight, half = model().learn(600), model().learn(300)
    half.save(tmp_path / "m.zip")
    resumed = ContinuousActionQ.load(tmp_path / "m.zip", env=half.get_env(), force_reset=False)
    loaded = [robot.__dict__.copy() for robot in resumed.policy.learner.robots]
    resumed.learn(300, reset_num_timesteps=False)
    for name in arrays:
        np.testing.assert_array_equal(getattr(resumed.policy.itpm, name), getattr(straight.policy.itpm, name))
    resumed.loaded_robots = loaded  # the robots' state as loaded, before the 300 more steps
    return straight, half, resumed
