"""Model files: plain-data encoding, atomic saves, refusal of bad, foreign and pickled files."""

from __future__ import annotations

import collections
import errno
import io
import json
import os
import pickle
import subprocess
import sys
import time
import zipfile

import cloudpickle
import gymnasium as gym
import numpy as np
import pytest
import torch as th
from model_files import (
    MarkerPayload,
    StepReflex,
    UnregisteredReflex,
    example,
    fail_on_second_entry,
    pickled_entry,
    rewrite,
    rng_after_draws,
)
from stable_baselines3.common.save_util import load_from_zip_file, save_to_zip_file
from stable_baselines3.common.utils import ConstantSchedule, FloatSchedule, LinearSchedule

from sb3_cq import serialization as ser
from sb3_cq.serialization import (
    FORMAT_ENTRY,
    CorruptModelFileError,
    SpaceMismatchError,
    UnsafeEntryError,
    UnsupportedFormatVersionError,
    WrongFormatError,
    check_spaces_match,
    decode_value,
    encode_value,
    read_model_file,
    register_safe_class,
    write_model_file,
)


def _spaces():
    return [
        gym.spaces.Box(0.0, 1.0, (16,), np.float32),
        gym.spaces.Box(-np.inf, np.inf, (2, 3), np.float64),
        gym.spaces.Box(np.array([-1.0, 0.0], np.float32), np.array([1.0, 2.0], np.float32)),
        gym.spaces.Discrete(5),
        gym.spaces.Discrete(3, start=-1),
        gym.spaces.MultiDiscrete([3, 4]),
        gym.spaces.MultiBinary(4),
        gym.spaces.Tuple([gym.spaces.Discrete(2), gym.spaces.Box(0, 1, (1,))]),
        gym.spaces.Dict({"a": gym.spaces.Discrete(2), "b": gym.spaces.Box(0, 1, (2,))}),
    ]


PLAIN_VALUES = {
    "none": None,
    "float": 0.1,
    "inf": float("inf"),
    "nested": {"a": [1, 2.5, "x"], "b": {"c": True}},
    "f32_array": np.linspace(0, 1, 7, dtype=np.float32).reshape(7, 1),
    "i64_array": np.arange(6, dtype=np.int64).reshape(2, 3),
    "bool_array": np.array([True, False]),
    "empty_array": np.zeros((0, 16)),
    "np_float": np.float32(0.3),
    "np_int": np.int64(7),
    "np_bool": np.bool_(True),
    "tuple": (1, (2.0, "a")),
    "deque": collections.deque([{"r": 1.0, "l": 250}], maxlen=100),
    "set": {(0, 1), (1, 2)},
    "int_keys": {0: "a", 1: "b"},
    "tensor": th.arange(4, dtype=th.float32),
}


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return (
            isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
        )
    if isinstance(a, th.Tensor):
        return isinstance(b, th.Tensor) and a.dtype == b.dtype and th.equal(a, b)
    if isinstance(a, np.generic):
        return type(a) is type(b) and a == b
    if isinstance(a, collections.deque):
        return isinstance(b, collections.deque) and a.maxlen == b.maxlen and list(a) == list(b)
    if isinstance(a, dict):
        return type(b) is dict and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


def _through_json(value):
    text = json.dumps(encode_value(value))
    assert ":serialized:" not in text
    return decode_value(json.loads(text))


@pytest.mark.parametrize("name", sorted(PLAIN_VALUES))
def test_plain_values_round_trip_exactly(name):
    value = PLAIN_VALUES[name]
    assert _same(value, _through_json(value))


@pytest.mark.parametrize("space", _spaces(), ids=lambda s: type(s).__name__)
def test_spaces_round_trip(space):
    space.seed(5)
    decoded = _through_json(space)
    assert decoded == space
    # the space's own random state travels too: it samples the same as the original
    assert _same(decoded.sample(), space.sample()) or isinstance(space, (gym.spaces.Tuple, gym.spaces.Dict))


@pytest.mark.parametrize("kind", ["generator", "random_state"])
def test_random_generators_continue_identically(kind):
    rng = rng_after_draws(kind)
    decoded = _through_json(rng)
    assert type(decoded) is type(rng)
    np.testing.assert_array_equal(decoded.random(100), rng.random(100))


@pytest.mark.parametrize(
    "schedule",
    [
        FloatSchedule(0.1),
        FloatSchedule(LinearSchedule(0.5, 0.05, 0.3)),
        ConstantSchedule(0.2),
        LinearSchedule(1.0, 0.0, 1.0),
    ],
    ids=repr,
)
def test_schedules_are_plain_data(schedule):
    decoded = _through_json(schedule)
    assert type(decoded) is type(schedule)
    for progress in np.linspace(1.0, 0.0, 11):
        assert decoded(progress) == schedule(progress)


def test_rl_zoo_linear_schedule_is_plain_data():
    from rl_zoo3.utils import linear_schedule

    schedule = linear_schedule(0.3)
    decoded = _through_json(schedule)
    assert [decoded(p) for p in (1.0, 0.4, 0.0)] == [schedule(p) for p in (1.0, 0.4, 0.0)]


def test_registered_object_is_rebuilt_from_its_params():
    reflex = StepReflex(0.7, (1, 3))
    decoded = _through_json(reflex)
    assert type(decoded) is StepReflex and decoded.get_params() == reflex.get_params()
    obs = np.array([0.1, 0.9])
    assert decoded(obs) == reflex(obs)


def test_unregistered_class_outside_trusted_packages_is_refused():
    encoded = encode_value(UnregisteredReflex())
    with pytest.raises(UnsafeEntryError, match="outside what load may import"):
        decode_value(encoded, where="data['reflex']")


@pytest.mark.parametrize(
    ("cls_name", "message"),
    [
        ("subprocess:Popen", "outside what load may import"),
        ("os:system", "outside what load may import"),
        ("builtins:eval", "outside what load may import"),
        ("sb3_cq.serialization.archive:ModelFile", "no get_params"),
        ("sb3_cq.serialization:Popen", "not a class defined in module"),
        ("sb3_cq.serialization:os.system", "not a plain module-level class name"),
        ("sb3_cq.serialization", "not of the form"),
        ("sb3_cq.zoo.__main__:main", "not a plain module-level class name"),
        ("sb3_cq.serialization:__builtins__", "not a plain module-level class name"),
    ],
)
def test_object_entries_only_build_allowlisted_classes(monkeypatch, cls_name, message):
    # a trusted module that re-exports a dangerous class must not make it loadable
    monkeypatch.setattr(ser, "Popen", subprocess.Popen, raising=False)
    entry = {":sb3_cq:": "object", "cls": cls_name, "params": {"args": ["true"]}}
    with pytest.raises((UnsafeEntryError, CorruptModelFileError), match=message):
        decode_value(entry, where="data['reflex']")


def test_a_refused_module_is_never_imported():
    module = "sb3_cq_never_imported_module"
    entry = {":sb3_cq:": "class", "cls": f"{module}:Thing"}
    with pytest.raises(UnsafeEntryError):
        decode_value(entry)
    assert module not in sys.modules


# ------------------------------------------------------------------------------------------- files
def test_file_round_trip(tmp_path):
    path, data, params = example(tmp_path)
    loaded = read_model_file(path)
    assert loaded.version == ser.FORMAT_VERSION
    assert loaded.data["observation_space"] == data["observation_space"]
    assert loaded.data["num_timesteps"] == 500
    np.testing.assert_array_equal(loaded.data["_last_obs"], data["_last_obs"])
    np.testing.assert_array_equal(loaded.data["rng"].random(5), data["rng"].random(5))
    assert th.equal(loaded.params["policy"]["positions"], params["policy"]["positions"])
    assert float(loaded.pytorch_variables["rho"]) == 0.25


def test_file_has_sb3_layout_and_sb3_reads_it_without_unpickling(tmp_path):
    path, _, params = example(tmp_path)
    with zipfile.ZipFile(path) as archive:
        names = set(archive.namelist())
        raw = archive.read("data").decode()
    assert {
        "data",
        "policy.pth",
        "pytorch_variables.pth",
        "_stable_baselines3_version",
        "system_info.txt",
    } <= names
    assert FORMAT_ENTRY in names
    assert ":serialized:" not in raw
    data, sb3_params, variables = load_from_zip_file(path)
    assert data["num_timesteps"] == 500
    assert th.equal(sb3_params["policy"]["positions"], params["policy"]["positions"])
    assert float(variables["rho"]) == 0.25


def test_path_without_suffix_gets_zip_as_in_sb3(tmp_path):
    write_model_file(tmp_path / "model", {"a": 1}, {})
    assert (tmp_path / "model.zip").is_file()
    assert read_model_file(tmp_path / "model").data == {"a": 1}


def test_file_objects_work(tmp_path):
    buffer = io.BytesIO()
    write_model_file(buffer, {"a": (1, 2)}, {"policy": {"x": th.ones(2)}})
    buffer.seek(0)
    assert read_model_file(buffer).data == {"a": (1, 2)}


# -------------------------------------------------------------------------------------- atomic save
def _fail_fsync(monkeypatch):
    def fsync(fd):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(os, "fsync", fsync)


def _fail_rename(monkeypatch):
    def replace(src, dst):
        raise OSError(errno.EXDEV, "Invalid cross-device link")

    monkeypatch.setattr(os, "replace", replace)


@pytest.mark.parametrize("fault", [fail_on_second_entry, _fail_fsync, _fail_rename])
def test_save_failing_half_way_leaves_the_previous_file_intact(tmp_path, monkeypatch, fault):
    path, _, _ = example(tmp_path)
    before = path.read_bytes()
    fault(monkeypatch)
    with pytest.raises(OSError):
        write_model_file(path, {"num_timesteps": 1_000}, {"policy": {"positions": th.rand(500, 16)}})
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert read_model_file(path).data["num_timesteps"] == 500
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.zip"], "a temporary file was left behind"


def test_save_keeps_the_file_mode_and_leaves_no_temporary(tmp_path):
    path, _, _ = example(tmp_path)
    os.chmod(path, 0o640)
    write_model_file(path, {"a": 1}, {})
    assert (path.stat().st_mode & 0o777) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["model.zip"]


def test_a_save_removes_the_stale_temporaries_of_killed_saves_of_the_same_file_only(tmp_path):
    path, _, _ = example(tmp_path)
    old = time.time() - 3600
    stale = [tmp_path / ".model.zip.0123456789ab.tmp", tmp_path / ".model.zip.ffffffffffff.tmp"]
    fresh = tmp_path / ".model.zip.aaaaaaaaaaaa.tmp"  # a save in progress elsewhere: too young to touch
    other = [
        tmp_path / ".other.zip.0123456789ab.tmp",  # another target's
        tmp_path / ".model.zip.0123456789AB.tmp",  # not our pattern (upper-case hex)
        tmp_path / ".model.zip.0123456789a.tmp",  # 11 digits
        tmp_path / "model.zip.0123456789ab.tmp",  # not hidden
        tmp_path / ".model.zip.0123456789ab.tmp.keep",
    ]
    for file in [*stale, fresh, *other]:
        file.write_bytes(b"partial")
        if file is not fresh:
            os.utime(file, (old, old))
    folder = tmp_path / ".model.zip.bbbbbbbbbbbb.tmp"  # a folder of that name is not ours
    folder.mkdir()
    os.utime(folder, (old, old))
    write_model_file(path, {"num_timesteps": 7}, {})
    assert read_model_file(path).data["num_timesteps"] == 7
    assert not any(file.exists() for file in stale)
    assert fresh.exists() and folder.is_dir() and all(file.exists() for file in other)


def test_killed_saves_do_not_pile_up_temporaries(tmp_path):
    """kill -9 during save() leaves a temporary; the next save removes it once it is stale."""
    path = tmp_path / "big.zip"
    code = f"""
import os, signal, zipfile
import torch as th
from sb3_cq.serialization import write_model_file
original = zipfile.ZipFile.writestr
def writestr(self, name, blob, *args, **kwargs):
    original(self, name, blob, *args, **kwargs)
    if name == "policy.pth":
        os.kill(os.getpid(), signal.SIGKILL)  # mid-save, after the temporary file was created
zipfile.ZipFile.writestr = writestr
write_model_file({str(path)!r}, {{"a": 1}}, {{"policy": {{"x": th.zeros(1000)}}}})
"""
    future = time.time() + 3600
    for _ in range(3):
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=1800)
        assert result.returncode == -9
        # fresh for the saves that follow however slowly they start (a loaded machine takes a minute to
        # import torch, and STALE_TEMPORARY_SECONDS is 60): the test, not the clock, ages them below
        for file in tmp_path.glob(".big.zip.*.tmp"):
            os.utime(file, (future, future))
    left = sorted(tmp_path.glob(".big.zip.*.tmp"))
    assert len(left) == 3 and not path.exists()
    old = time.time() - 120
    for file in left:
        os.utime(file, (old, old))
    write_model_file(path, {"a": 2}, {})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["big.zip"]
    assert read_model_file(path).data["a"] == 2


# -------------------------------------------------------------------------------- bad files refused
@pytest.mark.parametrize("fraction", [0.02, 0.3, 0.7, 0.99])
def test_truncated_file_is_refused_as_corrupt(tmp_path, fraction):
    path, _, _ = example(tmp_path)
    blob = path.read_bytes()
    path.write_bytes(blob[: int(len(blob) * fraction)])
    with pytest.raises(CorruptModelFileError, match="truncated"):
        read_model_file(path)


@pytest.mark.parametrize("entry", ["data", "policy.pth", "pytorch_variables.pth", FORMAT_ENTRY])
@pytest.mark.parametrize("where", [0.0, 0.5, 0.99])
def test_flipped_byte_in_any_entry_is_refused_as_corrupt(tmp_path, entry, where):
    path, _, _ = example(tmp_path)
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo(entry)
    blob = bytearray(path.read_bytes())
    # the entry's compressed bytes start after its local header (30 bytes + name + extra field)
    name_len = int.from_bytes(blob[info.header_offset + 26 : info.header_offset + 28], "little")
    extra_len = int.from_bytes(blob[info.header_offset + 28 : info.header_offset + 30], "little")
    start = info.header_offset + 30 + name_len + extra_len
    blob[start + int((info.compress_size - 1) * where)] ^= 0xFF
    path.write_bytes(bytes(blob))
    with pytest.raises(CorruptModelFileError):
        read_model_file(path)


def test_empty_and_foreign_files_are_refused_as_wrong_format(tmp_path):
    (tmp_path / "empty.zip").write_bytes(b"")
    (tmp_path / "text.zip").write_text("hello")
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as archive:
        archive.writestr("readme.txt", "not a model")
    for name in ("empty.zip", "text.zip"):
        with pytest.raises(WrongFormatError, match="not a zip archive"):
            read_model_file(tmp_path / name)
    with pytest.raises(WrongFormatError, match="not a model file"):
        read_model_file(tmp_path / "other.zip")


def test_other_format_name_is_refused(tmp_path):
    path, _, _ = example(tmp_path)

    def rename(entries):
        manifest = json.loads(entries[FORMAT_ENTRY])
        manifest["format"] = "someone-else"
        entries[FORMAT_ENTRY] = json.dumps(manifest).encode()

    rewrite(path, rename)
    with pytest.raises(WrongFormatError, match="someone-else"):
        read_model_file(path)


def test_newer_format_version_is_refused_with_upgrade_advice(tmp_path):
    path, _, _ = example(tmp_path)

    def bump(entries):
        manifest = json.loads(entries[FORMAT_ENTRY])
        manifest["version"] = ser.FORMAT_VERSION + 1
        entries[FORMAT_ENTRY] = json.dumps(manifest).encode()

    rewrite(path, bump)
    with pytest.raises(UnsupportedFormatVersionError, match="upgrade sb3-cq"):
        read_model_file(path)


def test_sb3_generic_file_is_version_0_refused_with_conversion_advice(tmp_path):
    path = tmp_path / "generic.zip"
    save_to_zip_file(path, data={"learning_rate": 0.1, "lr_schedule": FloatSchedule(0.1)}, params={})
    with pytest.raises(UnsupportedFormatVersionError, match=r"version 0.*allow_pickle=True\)\.save"):
        read_model_file(path)
    loaded = read_model_file(path, allow_pickle=True)
    assert loaded.version == 0 and loaded.data["lr_schedule"](0.5) == 0.1


def test_reading_changes_nothing_on_disk(tmp_path):
    path, _, _ = example(tmp_path)
    before = (path.read_bytes(), path.stat().st_mtime_ns)
    read_model_file(path)
    blob = bytearray(path.read_bytes())
    blob[len(blob) // 2] ^= 0xFF
    path.write_bytes(bytes(blob))
    corrupted = (path.read_bytes(), path.stat().st_mtime_ns)
    with pytest.raises(CorruptModelFileError):
        read_model_file(path)
    assert (path.read_bytes(), path.stat().st_mtime_ns) == corrupted
    assert before[0] != corrupted[0]


# ------------------------------------------------------------------------------------ pickled entries
@pytest.mark.parametrize("entry", ["learning_rate", "reflex"])
def test_pickled_data_entry_is_refused_by_name_and_never_runs(tmp_path, entry):
    path, _, _ = example(tmp_path)
    marker = tmp_path / "pwned"

    def inject(entries):
        data = json.loads(entries["data"])
        data[entry] = pickled_entry(MarkerPayload(str(marker)))
        entries["data"] = json.dumps(data).encode()

    rewrite(path, inject)
    with pytest.raises(UnsafeEntryError, match=rf"data\['{entry}'\] is a pickled object"):
        read_model_file(path)
    assert not marker.exists()
    # the same file with the explicit opt-in does unpickle: the payload is real
    read_model_file(path, allow_pickle=True)
    assert marker.exists()


def test_pickle_nested_deep_inside_an_entry_is_refused(tmp_path):
    path, _, _ = example(tmp_path)
    marker = tmp_path / "pwned"

    def inject(entries):
        data = json.loads(entries["data"])
        data["policy_kwargs"] = {"net": [1, {"act": pickled_entry(MarkerPayload(str(marker)))}]}
        entries["data"] = json.dumps(data).encode()

    rewrite(path, inject)
    with pytest.raises(UnsafeEntryError, match=r"data\['policy_kwargs'\]\['net'\]\[1\]\['act'\]"):
        read_model_file(path)
    assert not marker.exists()


def test_pickle_inside_a_pth_entry_is_refused(tmp_path):
    path, _, _ = example(tmp_path)
    marker = tmp_path / "pwned"

    def inject(entries):
        buffer = io.BytesIO()
        th.save({"positions": th.zeros(2), "evil": MarkerPayload(str(marker))}, buffer)
        entries["policy.pth"] = buffer.getvalue()

    rewrite(path, inject)
    with pytest.raises(UnsafeEntryError, match=r"policy\.pth"):
        read_model_file(path)
    assert not marker.exists()


def test_custom_objects_replace_a_pickled_entry(tmp_path):
    path, _, _ = example(tmp_path)

    def inject(entries):
        data = json.loads(entries["data"])
        data["learning_rate"] = pickled_entry(MarkerPayload(str(tmp_path / "pwned")))
        entries["data"] = json.dumps(data).encode()

    rewrite(path, inject)
    loaded = read_model_file(path, custom_objects={"learning_rate": 0.05})
    assert loaded.data["learning_rate"] == 0.05
    assert not (tmp_path / "pwned").exists()


def test_value_without_plain_form_is_pickled_with_a_warning_and_refused_on_load(tmp_path):
    path = tmp_path / "lambda.zip"
    with pytest.warns(UserWarning, match="'learning_rate'.*pickled entry"):
        write_model_file(path, {"learning_rate": lambda progress: 0.1 * progress}, {})
    with pytest.raises(UnsafeEntryError, match=r"data\['learning_rate'\]"):
        read_model_file(path)
    assert read_model_file(path, allow_pickle=True).data["learning_rate"](0.5) == pytest.approx(0.05)


def test_pickle_module_is_not_needed_to_read_our_files(tmp_path, monkeypatch):
    path, _, _ = example(tmp_path)

    def refuse(*args, **kwargs):
        raise AssertionError("pickle.loads was called")

    monkeypatch.setattr(pickle, "loads", refuse)
    monkeypatch.setattr(cloudpickle, "loads", refuse)
    read_model_file(path)


# ------------------------------------------------------------------------------------------- spaces
@pytest.mark.parametrize(
    ("obs_space", "act_space", "which"),
    [
        (
            gym.spaces.Box(0.0, 1.0, (15,), np.float32),
            gym.spaces.Box(-1.0, 1.0, (1,), np.float32),
            "observation",
        ),
        (gym.spaces.Box(0.0, 1.0, (16,), np.float32), gym.spaces.Discrete(5), "action"),
    ],
)
def test_space_mismatch_names_the_space(obs_space, act_space, which):
    saved_obs = gym.spaces.Box(0.0, 1.0, (16,), np.float32)
    saved_act = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    check_spaces_match(saved_obs, saved_act, saved_obs, saved_act)
    with pytest.raises(SpaceMismatchError, match=f"model's {which} space"):
        check_spaces_match(saved_obs, saved_act, obs_space, act_space)


def test_register_safe_class_rejects_non_classes():
    with pytest.raises(TypeError, match="takes a class"):
        register_safe_class(StepReflex())  # type: ignore[arg-type]
