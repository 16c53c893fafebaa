"""Whatever learn() builds, save() writes and load() reads: the map's limits (MAX_UNITS, MAX_DEGREE, the
adjacency array's size) hold while learning, each reached here, saved and loaded (issue 21, item 3)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import sb3_cq.map.limits
from sb3_cq import ContinuousActionQ
from sb3_cq.map.itpm import ITPM
from sb3_cq.map.limits import adjacency_fits


class Hub(gym.Env):
    """A D-dimensional env whose situations alternate between the origin and a new far point along the next
    axis: each new unit's nearest unit is the origin's, so rule 1A joins every new unit to it (a hub)."""

    def __init__(self, dim: int = 64) -> None:
        self.observation_space = spaces.Box(-10.0, 10.0, (dim,), np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.t = 0

    def reflex(self, obs: np.ndarray) -> np.ndarray:
        return np.array([0.0], dtype=np.float32)

    def _obs(self) -> np.ndarray:
        x = np.zeros(self.observation_space.shape)
        if self.t % 2:
            x[(self.t // 2) % len(x)] = 1.0 + 0.01 * (self.t // (2 * len(x)))  # a new point every time
        return x

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.t = 0
        return self._obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        self.t += 1
        return self._obs(), 0.0, False, False, {"failure": False}


def _saved_and_loaded(model: ContinuousActionQ, tmp_path) -> ContinuousActionQ:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "model attribute 'reflex'")  # a bound method: given back on load
        model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip", custom_objects={"reflex": model.reflex})
    assert loaded.policy.itpm.n_units == model.policy.itpm.n_units
    assert loaded.policy.itpm.edges == model.policy.itpm.edges
    return loaded


def test_learning_stops_inserting_at_max_units_and_the_file_loads(tmp_path, monkeypatch):
    monkeypatch.setattr(sb3_cq.map.limits, "MAX_UNITS", 20)
    model = ContinuousActionQ("ITPMPolicy", Hub(dim=8), seed=0)
    with pytest.warns(
        RuntimeWarning, match=r"sb3_cq.map.limits.MAX_UNITS = 20, the most units a model file may"
    ):
        model.learn(200)
    assert model.policy.itpm.n_units == 20
    _saved_and_loaded(model, tmp_path)


def test_a_hub_stops_at_max_degree_and_the_file_loads(tmp_path, monkeypatch):
    monkeypatch.setattr(sb3_cq.map.limits, "MAX_DEGREE", 32)
    model = ContinuousActionQ("ITPMPolicy", Hub(dim=64), seed=0, receptive_field=0.5)
    with pytest.warns(RuntimeWarning, match=r"has 32 neighbours.*MAX_DEGREE = 32"):
        model.learn(300)
    itpm = model.policy.itpm
    degree = max(len(itpm.neighbors(i)) for i in range(itpm.n_units))
    assert degree == 32 and itpm.n_units > 40  # the hub is full; units are still inserted
    _saved_and_loaded(model, tmp_path)
    monkeypatch.setattr(
        sb3_cq.map.limits, "MAX_DEGREE", 64
    )  # the limit is the loader's: a wider one loads too
    _saved_and_loaded(model, tmp_path)


def test_the_adjacency_array_never_outgrows_what_a_file_may_hold(tmp_path, monkeypatch):
    # an allowance of 12,000 bytes: 64 units x 16 columns (8,192 bytes) fit, 32 columns or 128 units do not,
    # so the hub's row is not widened and the map stops at 64 units, as a file of it must load
    monkeypatch.setattr(sb3_cq.map.limits, "MAX_ADJACENCY_BYTES", 12_000)
    monkeypatch.setattr(sb3_cq.map.limits, "MAX_ADJACENCY_FACTOR", 0)
    model = ContinuousActionQ("ITPMPolicy", Hub(dim=64), seed=0, receptive_field=0.5)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        model.learn(300)
    messages = [str(w.message) for w in record]
    assert any("rule 1 makes no more edges" in m for m in messages)
    assert any("its adjacency array (16 neighbours wide) would take more" in m for m in messages)
    itpm = model.policy.itpm
    assert itpm.arrays.neighbors.shape[1] == 16 and itpm.n_units == 64
    assert adjacency_fits(64, 16, 0) and not adjacency_fits(64, 32, 0) and not adjacency_fits(65, 16, 0)
    _saved_and_loaded(model, tmp_path)


def test_an_itpm_refuses_a_unit_past_its_limit_with_the_reason():
    itpm = ITPM(1, 2, receptive_field=0.1, nearest_lr=0.0, neighbor_lr=0.0, max_units=1)
    itpm.add_unit(np.zeros(1), np.zeros(2), np.zeros(2))
    assert itpm.is_full and itpm.full_reason == "max_units=1"
    with pytest.raises(RuntimeError, match=r"the map is full \(1 units\): max_units=1"):
        itpm.add_unit(np.ones(1), np.zeros(2), np.zeros(2))


def test_save_refuses_a_map_that_load_would_refuse(tmp_path):
    model = ContinuousActionQ("ITPMPolicy", Hub(dim=4), seed=0).learn(20)
    model.policy.itpm.arrays.q[0, 0] = np.nan  # not reachable by learning any more: a damaged model
    with pytest.raises(ValueError, match=r"cannot be saved: load\(\) would refuse it.*'q_values' holds NaN"):
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "model attribute 'reflex'")
            model.save(tmp_path / "bad.zip")
    assert not (tmp_path / "bad.zip").exists()
