"""Tampered model files (issue 9): every attack ends in a named ModelFileError, never a crash or a blow-up.

Each file here is a valid model file with one entry changed and the manifest's hashes recomputed (what an
attacker can do): out-of-range indices that would reach the numba kernels, stride-0 tensors and zip bombs
that would make a small file allocate gigabytes, NaN/inf state, malformed JSON values and attributes.
Both ``ContinuousActionQ.load`` and ``set_parameters(path)`` are attacked.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile

import numpy as np
import pytest
import torch as th
from corridor import make_corridor

from sb3_cq import ContinuousActionQ
from sb3_cq import serialization as ser
from sb3_cq.map import limits
from sb3_cq.serialization import FORMAT_ENTRY, CorruptModelFileError, ModelFileError, WrongFormatError


@pytest.fixture(scope="module")
def valid_file(tmp_path_factory):
    model = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=0).learn(300)
    path = tmp_path_factory.mktemp("attacks") / "valid.zip"
    model.save(path)
    return path


def rewrite(path, mutate, name="bad.zip"):
    """A copy of the file with mutate(entries) applied and the manifest's hashes recomputed."""
    with zipfile.ZipFile(path) as archive:
        entries = {n: archive.read(n) for n in archive.namelist()}
    mutate(entries)
    if FORMAT_ENTRY in entries:
        manifest = json.loads(entries[FORMAT_ENTRY])
        manifest["sha256"] = {
            n: hashlib.sha256(b).hexdigest() for n, b in entries.items() if n != FORMAT_ENTRY
        }
        entries[FORMAT_ENTRY] = json.dumps(manifest).encode()
    out = path.parent / name
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for n, blob in entries.items():
            archive.writestr(n, blob)
    return out


def with_extra_state(path, change, name="bad.zip"):
    def mutate(entries):
        state = th.load(io.BytesIO(entries["policy.pth"]), weights_only=True)
        change(state["_extra_state"])
        buffer = io.BytesIO()
        th.save(state, buffer)
        entries["policy.pth"] = buffer.getvalue()

    return rewrite(path, mutate, name)


def with_data(path, change, name="bad.zip"):
    def mutate(entries):
        data = json.loads(entries["data"])
        change(data)
        entries["data"] = json.dumps(data).encode()

    return rewrite(path, mutate, name)


def setter(key, value):
    def change(state):
        state[key] = value(state) if callable(value) else value

    return change


def state_of(model):
    return {
        k: (v.clone() if isinstance(v, th.Tensor) else v) for k, v in model.policy.get_extra_state().items()
    }


def assert_same_state(a, b):
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], th.Tensor):
            assert th.equal(a[key], b[key]), key
        else:
            assert a[key] == b[key], key


def assert_refused(path, error, match):
    """load() and set_parameters(path) both refuse the file; set_parameters leaves the model unchanged."""
    with pytest.raises(error, match=match):
        ContinuousActionQ.load(path, env=make_corridor())
    model = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=1).learn(60)
    before = state_of(model)
    with pytest.raises(error, match=match):
        model.set_parameters(str(path))
    assert_same_state(state_of(model), before)
    model.learn(20)  # still usable


# ------------------------------------------------------------------------------ indices (segfaults)
def _m(state):
    return state["q_values"].shape[1]


INDEX_ATTACKS = {
    "active far out of range": ("active", th.tensor([10**9]), r"entry 'active': expected distinct unit"),
    "active just out of range": ("active", lambda s: th.tensor([len(s["positions"])]), "entry 'active'"),
    "active negative": ("active", th.tensor([-1]), "entry 'active'"),
    "active repeated": ("active", th.tensor([0, 0]), "entry 'active'"),
    "active of floats": ("active", th.tensor([0.0]), r"entry 'active': expected a 1-D int64"),
    "active 2-D": ("active", th.tensor([[0]]), r"entry 'active': expected a 1-D int64"),
    "unit out of range": ("unit", 10**9, r"entry 'unit': expected an integer in \[-1, "),
    "unit below -1": ("unit", -2, "entry 'unit'"),
    "unit a float": ("unit", 1.0, "entry 'unit'"),
    "action index out of range": (
        "action_index",
        10**9,
        r"entry 'action_index': expected an integer in \[0, 5\)",
    ),
    "action index negative": ("action_index", -1, "entry 'action_index'"),
    "edge to a missing unit": (
        "edges",
        lambda s: th.tensor([[0, len(s["positions"])]]),
        r"entry 'edges': expected pairs \(i, j\) with 0 <= i < j",
    ),
    "edge far out of range": ("edges", th.tensor([[0, 10**9]]), "entry 'edges'"),
    "negative edge": ("edges", th.tensor([[-5, 1]]), "entry 'edges'"),
    "self-loop": ("edges", th.tensor([[1, 1]]), "entry 'edges'"),
    "repeated edge": ("edges", th.tensor([[0, 1], [0, 1]]), r"entry 'edges': expected each edge once"),
    "edges of floats": ("edges", th.tensor([[0.0, 1.0]]), r"entry 'edges': expected a 2-D int64"),
    "edges 1-D": ("edges", th.tensor([0, 1]), r"entry 'edges': expected a 2-D int64"),
    "positions of float32": (
        "positions",
        lambda s: s["positions"].float(),
        r"entry 'positions': expected a 2-D float64 array, got float32",
    ),
    "q-values of the wrong width": (
        "q_values",
        lambda s: s["q_values"][:, :3].clone(),
        r"entry 'q_values': expected shape \(n, 5\)",
    ),
    "traces of the wrong length": ("traces", lambda s: s["traces"][:2].clone(), r"entry 'traces': 2 rows"),
    "a blend weight past the last action": ("right", 0.4, r"entries 'right'/'left'"),
    "a weight out of range": ("left", 7.0, r"entry 'left': expected a finite number in \[0.0, 0.5\]"),
    "greedy not a bool": ("greedy", "yes", "entry 'greedy': expected a bool"),
    "since_prune negative": ("since_prune", -3, "entry 'since_prune'"),
    "rng state overflowing": (
        "rng_state",
        json.dumps(
            {"bit_generator": "PCG64", "state": {"state": 10**60, "inc": 1}, "has_uint32": 0, "uinteger": 0}
        ),
        "entry 'rng_state'",
    ),
    "rng state not JSON": ("rng_state", "abc", "entry 'rng_state'"),
    "rng state a number": ("rng_state", 5, "entry 'rng_state'"),
    "unknown entry": ("surprise", th.tensor([1.0]), r"unknown \['surprise'\]"),
    "positions a list": (
        "positions",
        [[0.0] * 16],
        r"entry 'positions': expected a 2-D float64 array, got list",
    ),
}


@pytest.mark.parametrize("case", sorted(INDEX_ATTACKS))
def test_out_of_range_indices_and_wrong_types_are_refused_before_any_kernel(valid_file, case):
    key, value, match = INDEX_ATTACKS[case]
    if case == "a blend weight past the last action":
        change = lambda s: s.update(right=0.4, action_index=_m(s) - 1)  # noqa: E731
    else:
        change = setter(key, value)
    bad = with_extra_state(valid_file, change)
    assert_refused(bad, CorruptModelFileError, match)


def test_missing_entry_is_refused(valid_file):
    bad = with_extra_state(valid_file, lambda s: s.pop("rho"))
    assert_refused(bad, CorruptModelFileError, r"missing \['rho'\]")


def test_extra_state_that_is_not_a_dict_is_refused(valid_file):
    def change(entries):
        state = th.load(io.BytesIO(entries["policy.pth"]), weights_only=True)
        state["_extra_state"] = [1, 2]
        buffer = io.BytesIO()
        th.save(state, buffer)
        entries["policy.pth"] = buffer.getvalue()

    bad = rewrite(valid_file, change)
    with pytest.raises(ModelFileError, match=r"map state|_extra_state"):
        ContinuousActionQ.load(bad)


# ------------------------------------------------------------------------------ memory from small files
@pytest.mark.parametrize(
    ("key", "tensor"),
    [
        ("positions", th.zeros(1, 1, dtype=th.float64).expand(10**6, 16)),
        ("positions", th.zeros(1, 1, dtype=th.float64).expand(10**8, 16)),
        ("q_values", th.zeros(1, 1, dtype=th.float64).expand(10**6, 5)),
        ("traces", th.zeros(1, 1, dtype=th.float64).expand(10**6, 5)),
        ("edges", th.zeros(1, 1, dtype=th.int64).expand(10**7, 2)),
        ("active", th.zeros(1, dtype=th.int64).expand(10**7)),
        ("positions", th.zeros(200, dtype=th.float64).as_strided((100, 16), (1, 1))),
    ],
)
def test_stride_zero_and_overlapping_tensors_are_refused_before_any_copy(valid_file, key, tensor):
    bad = with_extra_state(valid_file, setter(key, tensor))
    assert bad.stat().st_size < 100_000  # a small file that would expand to megabytes or gigabytes
    assert_refused(bad, CorruptModelFileError, r"over a storage of [0-9,]+ bytes \(stride 0 or overlapping")


def test_more_units_than_the_stated_limit_are_refused(valid_file, monkeypatch):
    monkeypatch.setattr(limits, "MAX_UNITS", 10)
    assert_refused(valid_file, CorruptModelFileError, r"more than sb3_cq.map.limits.MAX_UNITS = 10")


def test_a_unit_with_more_neighbours_than_the_stated_limit_is_refused(valid_file):
    n = 1100

    def star(state):
        state["positions"] = th.rand(n, 16, dtype=th.float64)
        state["q_values"] = th.rand(n, 5, dtype=th.float64)
        state["traces"] = th.zeros(n, 5, dtype=th.float64)
        state["edges"] = th.stack([th.zeros(n - 1, dtype=th.int64), th.arange(1, n)], dim=1)
        state["active"] = th.zeros(0, dtype=th.int64)
        state["unit"] = -1

    bad = with_extra_state(valid_file, star)
    assert_refused(
        bad, CorruptModelFileError, r"a unit has 1099 neighbours, more than sb3_cq.map.limits.MAX_DEGREE"
    )


def test_data_entry_past_its_limit_is_refused_before_inflating(valid_file):
    def bomb(entries):
        entries["data"] = b" " * (ser.MAX_ENTRY_BYTES["data"] + 1)

    bad = rewrite(valid_file, bomb)
    assert bad.stat().st_size < 200_000
    assert_refused(
        bad, CorruptModelFileError, r"entry 'data' declares [0-9,]+ bytes, more than the [0-9,]+ bytes"
    )


def test_an_entry_not_listed_in_the_manifest_is_refused(valid_file):
    def add(entries):
        entries["extra.pth"] = entries["pytorch_variables.pth"]

    bad = rewrite(valid_file, add)
    with zipfile.ZipFile(bad) as archive:
        manifest = json.loads(archive.read(FORMAT_ENTRY))
    manifest["sha256"].pop("extra.pth")
    entries = {}
    with zipfile.ZipFile(bad) as archive:
        entries = {n: archive.read(n) for n in archive.namelist()}
    entries[FORMAT_ENTRY] = json.dumps(manifest).encode()
    with zipfile.ZipFile(bad, "w") as archive:
        for n, blob in entries.items():
            archive.writestr(n, blob)
    assert_refused(bad, CorruptModelFileError, r"entries \['extra.pth'\] are not listed")


def test_n_actions_past_the_limit_is_refused(valid_file):
    bad = with_data(valid_file, lambda d: d.update(n_actions=10**7))
    assert_refused_load(
        bad, CorruptModelFileError, r"hyperparameter.*n_actions .M. must be at least 2 and at most 1024"
    )


def assert_refused_load(path, error, match):
    with pytest.raises(error, match=match):
        ContinuousActionQ.load(path, env=make_corridor())


# ------------------------------------------------------------------------------ non-finite state
@pytest.mark.parametrize("key", ["positions", "q_values", "traces"])
@pytest.mark.parametrize("bad_value", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_arrays_are_refused(valid_file, key, bad_value):
    def change(state):
        array = state[key].clone()
        array[0, 0] = bad_value
        state[key] = array

    assert_refused(
        with_extra_state(valid_file, change), CorruptModelFileError, f"entry '{key}' holds NaN or inf"
    )


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("q_values", 1e200, r"entry 'q_values' holds values beyond ±1e\+100"),
        ("positions", -1e101, r"entry 'positions' holds values beyond ±1e\+100"),
        ("traces", 1.5, r"entry 'traces': expected replacing traces in \[0, 1\]"),
        ("traces", -0.1, r"entry 'traces': expected replacing traces in \[0, 1\]"),
    ],
)
def test_values_whose_arithmetic_would_overflow_are_refused(valid_file, key, value, match):
    def change(state):
        array = state[key].clone()
        array[0, 0] = value
        state[key] = array

    assert_refused(with_extra_state(valid_file, change), CorruptModelFileError, match)


@pytest.mark.parametrize("key", ["rho", "beta", "right", "left"])
@pytest.mark.parametrize("bad_value", [float("nan"), float("inf")])
def test_non_finite_scalars_are_refused(valid_file, key, bad_value):
    bad = with_extra_state(valid_file, setter(key, bad_value))
    assert_refused(bad, CorruptModelFileError, f"entry '{key}': expected a finite number")


def test_non_finite_last_observation_is_refused(valid_file):
    def change(data):
        data["_last_obs"]["data"][3] = float("nan")

    match = r"'_last_obs' is a float32 array of shape \(1, 16\) holding NaN or inf: expected None or a finite"
    assert_refused_load(with_data(valid_file, change), CorruptModelFileError, match)


# ------------------------------------------------------------------------------ malformed JSON values
def _nested(depth):
    value = {}
    for _ in range(depth):
        value = {"a": value}
    return value


DATA_ATTACKS = {
    "600 dicts deep": (
        lambda d: d.update(deep=_nested(600)),
        CorruptModelFileError,
        "nested more than 32 levels",
    ),
    "seed 1e999": (
        lambda d: d.update(seed=float("inf")),
        CorruptModelFileError,
        "'seed' is inf: expected None or",
    ),
    "seed a string": (lambda d: d.update(seed="abc"), CorruptModelFileError, "'seed' is 'abc'"),
    "seed negative": (lambda d: d.update(seed=-1), CorruptModelFileError, "'seed' is -1"),
    "num_timesteps a string": (
        lambda d: d.update(num_timesteps="abc"),
        CorruptModelFileError,
        "'num_timesteps' is 'abc': expected an integer >= 0",
    ),
    "episode count negative": (lambda d: d.update(_episode_num=-4), CorruptModelFileError, "'_episode_num'"),
    "progress NaN": (
        lambda d: d.update(_current_progress_remaining=float("nan")),
        CorruptModelFileError,
        "_current_progress_remaining",
    ),
    "policy_class not an alias": (
        lambda d: d.update(policy_class="os.system"),
        WrongFormatError,
        "is not an ITPMPolicy",
    ),
    "policy_kwargs a list": (lambda d: d.update(policy_kwargs=[1]), CorruptModelFileError, "'policy_kwargs'"),
    "policy_kwargs unknown keyword": (
        lambda d: d.update(policy_kwargs={"bogus": 1}),
        CorruptModelFileError,
        "cannot be rebuilt",
    ),
    "initial_q a string": (
        lambda d: d.update(initial_q="abc"),
        CorruptModelFileError,
        "hyperparameter is invalid: initial_q must be a real number",
    ),
    "initial_q overflowing": (
        lambda d: d.update(initial_q=1e200),
        CorruptModelFileError,
        "initial_q .k_q. must be at most",
    ),
    "learning rate 50": (lambda d: d.update(learning_rate=50), CorruptModelFileError, r"learning_rate \(α\)"),
    "episode buffer of strings": (
        lambda d: d["ep_info_buffer"].update(items=["x"]),
        CorruptModelFileError,
        "'ep_info_buffer'",
    ),
    "window size zero": (
        lambda d: d.update(_stats_window_size=0),
        CorruptModelFileError,
        "_stats_window_size",
    ),
    "one episode buffer missing": (
        lambda d: d.update(ep_success_buffer=None),
        CorruptModelFileError,
        "must be both None",
    ),
    "verbose None": (
        lambda d: d.update(verbose=None),
        CorruptModelFileError,
        "'verbose' is None: expected 0, 1 or 2",
    ),
    "observation scale overflowing": (
        lambda d: d.update(observation_scale=1e-300),
        CorruptModelFileError,
        "cannot be rebuilt.*observation_scale must lie in",
    ),
    "tiny-map flag not a bool": (
        lambda d: d.update(_tiny_map_warned=[]),
        CorruptModelFileError,
        "_tiny_map_warned",
    ),
    "too many envs": (
        lambda d: d.update(n_envs=5000),
        CorruptModelFileError,
        r"'n_envs' is 5000: expected an integer in \[1, 1024\]",
    ),
    "episode starts a string": (
        lambda d: d.update(_last_episode_starts="x"),
        CorruptModelFileError,
        "'_last_episode_starts'",
    ),
}


@pytest.mark.parametrize("case", sorted(DATA_ATTACKS))
def test_malformed_data_values_are_refused_by_name(valid_file, case):
    change, error, match = DATA_ATTACKS[case]
    assert_refused_load(with_data(valid_file, change), error, match)


def test_json_nested_past_the_parser_s_recursion_limit_is_refused(valid_file):
    def mutate(entries):
        entries["data"] = entries["data"][:-1] + b', "deep": ' + b"[" * 100_000 + b"]" * 100_000 + b"}"

    assert_refused_load(rewrite(valid_file, mutate), CorruptModelFileError, "entry 'data'")


def test_policy_class_given_as_its_alias_is_accepted(valid_file):
    good = with_data(valid_file, lambda d: d.update(policy_class="ITPMPolicy"))
    model = ContinuousActionQ.load(good, env=make_corridor())
    model.learn(50, reset_num_timesteps=False)
    assert model.policy_class.__name__ == "ITPMPolicy"


@pytest.mark.parametrize("checksums", [[], None, "abc", {"data": 5}, {"data": ["x"]}])
def test_malformed_manifest_hashes_are_refused(valid_file, checksums):
    def mutate(entries):
        manifest = json.loads(entries[FORMAT_ENTRY])
        manifest["sha256"] = checksums
        entries[FORMAT_ENTRY] = json.dumps(manifest).encode()

    with zipfile.ZipFile(valid_file) as archive:
        entries = {n: archive.read(n) for n in archive.namelist()}
    mutate(entries)
    bad = valid_file.parent / "bad_manifest.zip"
    with zipfile.ZipFile(bad, "w") as archive:
        for n, blob in entries.items():
            archive.writestr(n, blob)
    assert_refused(bad, CorruptModelFileError, "'sha256' must map every entry's name to its SHA-256")


def test_the_untampered_file_still_loads_and_learns_on(valid_file):
    model = ContinuousActionQ.load(valid_file, env=make_corridor())
    model.learn(100, reset_num_timesteps=False)
    assert np.isfinite(model.policy.itpm.q_values).all()


def test_a_hub_whose_adjacency_array_dwarfs_the_map_is_refused(valid_file):
    n, hub = 100_000, 1000  # zeros compress to almost nothing; the adjacency array would take 1 GiB

    def change(state):
        state["positions"] = th.zeros(n, 16, dtype=th.float64)
        state["q_values"] = th.zeros(n, 5, dtype=th.float64)
        state["traces"] = th.zeros(n, 5, dtype=th.float64)
        state["edges"] = th.stack([th.zeros(hub, dtype=th.int64), th.arange(1, hub + 1)], dim=1)
        state["active"] = th.zeros(0, dtype=th.int64)
        state["unit"] = -1

    bad = with_extra_state(valid_file, change)
    assert_refused(
        bad, CorruptModelFileError, r"-byte adjacency array, more than sb3_cq.map.limits.MAX_ADJACENCY_FACTOR"
    )


def test_compressed_records_inside_a_pth_entry_are_refused(valid_file):
    def mutate(entries):
        with zipfile.ZipFile(io.BytesIO(entries["policy.pth"])) as inner:
            records = {n: inner.read(n) for n in inner.namelist()}
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as inner:
            for n, blob in records.items():
                inner.writestr(n, blob)
        entries["policy.pth"] = buffer.getvalue()

    assert_refused(rewrite(valid_file, mutate), CorruptModelFileError, "compressed or larger than the entry")


def test_a_pth_entry_in_torch_s_legacy_format_is_refused(valid_file):
    def mutate(entries):
        state = th.load(io.BytesIO(entries["policy.pth"]), weights_only=True)
        buffer = io.BytesIO()
        th.save(state, buffer, _use_new_zipfile_serialization=False)
        entries["policy.pth"] = buffer.getvalue()

    assert_refused(rewrite(valid_file, mutate), CorruptModelFileError, "not in torch's zip format")


def test_data_with_more_values_than_the_stated_limit_is_refused(valid_file):
    bad = with_data(valid_file, lambda d: d.update(junk=[0] * ser.MAX_DATA_VALUES))
    assert_refused_load(bad, CorruptModelFileError, r"entry 'data' holds more than 131,072 JSON values")


@pytest.fixture(scope="module")
def two_robot_file(tmp_path_factory):
    from stable_baselines3.common.vec_env import DummyVecEnv

    model = ContinuousActionQ("ITPMPolicy", DummyVecEnv([make_corridor, make_corridor]), seed=0).learn(300)
    path = tmp_path_factory.mktemp("robots") / "two.zip"
    model.save(path)
    return path


ROBOT_ATTACKS = {
    "too many robots": ("n_robots", 10**6, r"entry 'n_robots': expected an integer in \[1, 1024\]"),
    "robot's active out of range": ("robot1_active", th.tensor([10**9]), "entry 'robot1_active'"),
    "robot's unit out of range": ("robot1_pair", th.tensor([10**9, 0, 0, 1]), "entry 'robot1_pair'"),
    "robot's weight past the last action": ("robot1_pair", None, "entry 'robot1_weights'"),
    "robot's traces NaN": (
        "robot1_traces",
        "nan",
        r"entry 'robot1_traces': expected replacing traces in \[0, 1\]",
    ),
    "robot's traces stride 0": ("robot1_traces", "expand", r"stride 0 or overlapping"),
    "robot entry missing": ("robot1_weights", "drop", r"missing \['robot1_weights'\]"),
}


@pytest.mark.parametrize("case", sorted(ROBOT_ATTACKS))
def test_the_other_robots_entries_are_checked_like_the_first_s(two_robot_file, case):
    from stable_baselines3.common.vec_env import DummyVecEnv

    key, value, match = ROBOT_ATTACKS[case]

    def change(state):
        if value is None:
            m = state["q_values"].shape[1]
            state["robot1_pair"] = th.tensor([0, m - 1, 0, 1])
            state["robot1_weights"] = th.tensor([0.4, 0.0], dtype=th.float64)
        elif value == "nan":
            traces = state[key].clone()
            traces[0, 0] = float("nan")
            state[key] = traces
        elif value == "expand":
            state[key] = th.zeros(1, 1, dtype=th.float64).expand(*state[key].shape)
        elif value == "drop":
            state.pop(key)
        else:
            state[key] = value

    bad = with_extra_state(two_robot_file, change)
    with pytest.raises(CorruptModelFileError, match=match):
        ContinuousActionQ.load(bad, env=DummyVecEnv([make_corridor, make_corridor]))
    ContinuousActionQ.load(two_robot_file, env=DummyVecEnv([make_corridor, make_corridor])).learn(
        50, reset_num_timesteps=False
    )
