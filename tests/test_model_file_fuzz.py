"""Fuzzing model files (issue 9): a mutated file is refused with a ModelFileError, or loads into a model that
learns, predicts and stays finite. Never a crash, a raw exception or a NaN.

Each example takes a valid file (corridor env, a few hundred steps), mutates it the way an attacker can
(an entry of the map state or of ``data`` replaced, a tensor's shape, strides or dtype changed, an index
moved out of range, the manifest or an entry dropped) and recomputes the manifest's hashes.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import zipfile

import numpy as np
import pytest
import torch as th
from corridor import make_corridor
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from stable_baselines3.common.monitor import Monitor

from sb3_cq import ContinuousActionQ
from sb3_cq.serialization import FORMAT_ENTRY, ModelFileError

SCALAR_KEYS = ["rho", "beta", "unit", "action_index", "right", "left", "greedy", "max_units_warned",
               "since_prune", "rng_state"]  # fmt: skip
ARRAY_KEYS = ["positions", "q_values", "traces", "edges", "active"]
DTYPES = [th.float64, th.float32, th.float16, th.int64, th.int32, th.uint8, th.bool]

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=4),
    lambda children: (
        st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=3), children, max_size=3)
    ),
    max_leaves=8,
)
scalars = (
    st.integers(-3, 40)
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.booleans()
    | st.none()
    | st.text(max_size=4)
)


class ValidFile:
    """A valid model file's folder and entries (with a short repr for hypothesis's reports)."""

    def __init__(self, folder, entries):
        self.folder, self.entries = folder, entries

    def __repr__(self) -> str:
        return f"ValidFile({self.folder})"


@pytest.fixture(scope="module")
def valid(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fuzz")
    model = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=0).learn(400)
    path = folder / "valid.zip"
    model.save(path)
    with zipfile.ZipFile(path) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    return ValidFile(folder, entries)


@st.composite
def tensor_mutation(draw, original: th.Tensor):
    kind = draw(st.sampled_from(["expand", "dtype", "random", "element", "rows", "transpose", "fortran"]))
    if kind == "expand":  # a stride-0 view: tiny storage, huge logical size
        rows = draw(st.sampled_from([2, 1000, 10**6, 10**8]))
        shape = (rows, *original.shape[1:]) if original.dim() > 1 else (rows,)
        return th.zeros((1,) * len(shape), dtype=original.dtype).expand(*shape)
    if kind == "dtype":
        return original.to(draw(st.sampled_from(DTYPES)))
    if kind == "random":
        shape = draw(st.lists(st.integers(0, 20), min_size=0, max_size=3))
        dtype = draw(st.sampled_from([original.dtype, th.float64, th.int64]))
        if dtype.is_floating_point:
            return th.from_numpy(
                np.asarray(np.random.default_rng(draw(st.integers(0, 99))).normal(size=shape) * 3)
            ).to(dtype)
        return th.from_numpy(
            np.asarray(np.random.default_rng(draw(st.integers(0, 99))).integers(-3, 60, size=shape))
        ).to(dtype)
    if kind == "element" and original.numel():
        changed = original.clone()
        flat = changed.view(-1)
        index = draw(st.integers(0, flat.numel() - 1))
        if original.dtype.is_floating_point:
            flat[index] = draw(st.floats(allow_nan=True, allow_infinity=True))
        else:
            flat[index] = draw(st.integers(-(2**62), 2**62) | st.integers(-3, 60))
        return changed
    if kind == "rows" and original.dim() >= 1:
        start = draw(st.integers(0, max(0, len(original) - 1)))
        return original[start : start + draw(st.integers(0, 5))].clone()
    if kind == "transpose" and original.dim() == 2:
        return original.t()
    if kind == "fortran" and original.dim() == 2:  # same values, column-major strides: must be accepted
        return original.t().contiguous().t()
    return original


@st.composite
def mutated_entries(draw, valid):
    entries = dict(valid.entries)
    target = draw(st.sampled_from(["state scalar", "state array", "data", "manifest", "drop entry"]))
    if target.startswith("state"):
        state = th.load(io.BytesIO(entries["policy.pth"]), weights_only=True)
        extra = state["_extra_state"]
        if target == "state scalar":
            extra[draw(st.sampled_from(SCALAR_KEYS))] = draw(scalars)
        else:
            key = draw(st.sampled_from(ARRAY_KEYS))
            extra[key] = draw(tensor_mutation(extra[key]))
        buffer = io.BytesIO()
        th.save(state, buffer)
        entries["policy.pth"] = buffer.getvalue()
    elif target == "data":
        data = json.loads(entries["data"])
        key = draw(st.sampled_from(sorted(data)) | st.text(min_size=1, max_size=5))
        data[key] = draw(json_values)
        entries["data"] = json.dumps(data).encode()
    elif target == "manifest":
        manifest = json.loads(entries[FORMAT_ENTRY])
        manifest[draw(st.sampled_from(["sha256", "version", "format"]))] = draw(json_values)
        entries[FORMAT_ENTRY] = json.dumps(manifest).encode()
        return entries  # hashes left as mutated
    else:
        entries.pop(draw(st.sampled_from(sorted(entries))))
    if FORMAT_ENTRY in entries:
        manifest = json.loads(entries[FORMAT_ENTRY])
        manifest["sha256"] = {
            n: hashlib.sha256(b).hexdigest() for n, b in entries.items() if n != FORMAT_ENTRY
        }
        entries[FORMAT_ENTRY] = json.dumps(manifest).encode()
    return entries


@contextlib.contextmanager
def working_directory(folder):
    before = os.getcwd()
    os.chdir(folder)  # a mutated tensorboard_log may name a folder: keep it in the test's own
    try:
        yield
    finally:
        os.chdir(before)


def assert_finite_and_usable(model):
    learner = model.policy.learner
    itpm = learner.itpm
    assert np.isfinite(itpm.positions).all() and np.isfinite(itpm.q_values).all()
    assert np.isfinite(itpm.traces).all() and np.isfinite(learner.rho) and np.isfinite(learner.beta)
    obs = np.random.default_rng(0).random((8, 16)).astype(np.float32)
    actions, _ = model.predict(obs)
    assert np.isfinite(actions).all()


@settings(
    max_examples=int(os.environ.get("SB3CQ_FUZZ_EXAMPLES", 50)),
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data(), resume=st.booleans())
def test_a_mutated_model_file_is_refused_or_loads_into_a_sound_model(valid, data, resume):
    folder = valid.folder
    mutated = data.draw(mutated_entries(valid), label="entries")
    path = folder / "mutated.zip"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, blob in mutated.items():
            archive.writestr(name, blob)
    env = Monitor(make_corridor())
    env.reset(seed=3)
    with working_directory(folder):
        try:
            # resume=True keeps the file's last observation and current pair (the learner's saved unit and
            # action reach the compiled step directly); otherwise the env is reset, as SB3 does
            model = ContinuousActionQ.load(path, env=env, force_reset=not resume)
        except ModelFileError as error:
            event(f"refused: {type(error).__name__}")
            return
        event("accepted")
        model.learn(100, reset_num_timesteps=False)
    assert_finite_and_usable(model)
