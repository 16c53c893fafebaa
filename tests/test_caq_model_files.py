"""ContinuousActionQ's model files: plain data that round-trips, bad or foreign files refused without a
change, SB3's generic files converted only with the opt-in, saves that never lose the previous model."""

from __future__ import annotations

import io
import json
import os
import zipfile

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from model_files import MarkerPayload, StepReflex, example, fail_on_second_entry, pickled_entry, rewrite
from stable_baselines3.common.utils import FloatSchedule

from sb3_cq import serialization as ser
from sb3_cq.serialization import (
    CorruptModelFileError,
    SpaceMismatchError,
    UnsafeEntryError,
    UnsupportedFormatVersionError,
    WrongFormatError,
    decode_value,
    encode_value,
    read_model_file,
    write_model_file,
)


# ------------------------------------------------------------------------ ContinuousActionQ files
@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    import wallfollow  # noqa: F401  (registers the env ids)

    from sb3_cq import ContinuousActionQ

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0).learn(300)
    path = tmp_path_factory.mktemp("model") / "caq.zip"
    model.save(path)
    return model, path


def _global_rng_states():
    import random

    return random.getstate(), np.random.get_state()[1].tolist(), th.get_rng_state().tolist()


def _fresh_env(env_id="WallFollowing-v1"):
    env = gym.make(env_id)
    env.reset(seed=11)
    return env, json.dumps(env.unwrapped.np_random.bit_generator.state)


def test_model_file_is_plain_data_and_round_trips(model_file, tmp_path):
    from sb3_cq import ContinuousActionQ

    model, path = model_file
    with zipfile.ZipFile(path) as archive:
        raw = archive.read("data").decode()
    assert ":serialized:" not in raw
    assert '"cls": "wallfollow.reflex:PaperReflex"' in raw
    loaded = ContinuousActionQ.load(path)
    obs = np.random.default_rng(2).random((16, 16)).astype(np.float32)
    np.testing.assert_array_equal(loaded.predict(obs)[0], model.predict(obs)[0])
    assert (
        type(loaded.reflex) is type(model.reflex) and loaded.reflex.get_params() == model.reflex.get_params()
    )
    assert loaded.lr_schedule(0.3) == model.lr_schedule(0.3)
    assert "Stable-Baselines3" in read_model_file(path).system_info
    # SB3's own generic tools read it without unpickling anything
    fresh = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=1)
    fresh.set_parameters(str(path))
    np.testing.assert_array_equal(fresh.predict(obs)[0], model.predict(obs)[0])


def _damaged_copies(path, tmp_path):
    blob = path.read_bytes()
    truncated = tmp_path / "truncated.zip"
    truncated.write_bytes(blob[: len(blob) // 2])
    marker = tmp_path / "pwned"
    pickled = tmp_path / "pickled.zip"
    pickled.write_bytes(blob)

    def inject(entries):
        data = json.loads(entries["data"])
        data["reflex"] = pickled_entry(MarkerPayload(str(marker)))
        entries["data"] = json.dumps(data).encode()

    rewrite(pickled, inject)
    misfit = tmp_path / "misfit.zip"
    misfit.write_bytes(blob)

    def shrink_map(entries):
        state = th.load(io.BytesIO(entries["policy.pth"]), weights_only=True)
        state["_extra_state"]["positions"] = state["_extra_state"]["positions"][:, :15]
        buffer = io.BytesIO()
        th.save(state, buffer)
        entries["policy.pth"] = buffer.getvalue()

    rewrite(misfit, shrink_map)
    shadow = tmp_path / "shadow.zip"
    shadow.write_bytes(blob)

    def shadow_predict(entries):
        data = json.loads(entries["data"])
        data["predict"] = {":sb3_cq:": "class", "cls": "sb3_cq.caq.caq:ContinuousActionQ"}
        entries["data"] = json.dumps(data).encode()

    rewrite(shadow, shadow_predict)
    return {
        "shadows a method": (shadow, WrongFormatError, r"\['predict'\] would replace methods"),
        "truncated": (truncated, CorruptModelFileError, "truncated"),
        "pickled": (pickled, UnsafeEntryError, r"data\['reflex'\] is a pickled object"),
        "map does not fit": (misfit, CorruptModelFileError, "does not fit"),
        "wrong env": (path, SpaceMismatchError, "model's action space"),
    }, marker


@pytest.mark.parametrize(
    "case", ["truncated", "pickled", "map does not fit", "shadows a method", "wrong env"]
)
def test_bad_model_file_raises_and_changes_nothing(model_file, tmp_path, case):
    from sb3_cq import ContinuousActionQ

    _, path = model_file
    cases, marker = _damaged_copies(path, tmp_path)
    bad, error, message = cases[case]
    env, env_rng = _fresh_env("WallFollowingDiscrete-v1" if case == "wrong env" else "WallFollowing-v1")
    before = (bad.read_bytes(), _global_rng_states())
    with pytest.raises(error, match=message):
        ContinuousActionQ.load(bad, env=env)
    assert not marker.exists()
    assert (bad.read_bytes(), _global_rng_states()) == before, "load changed the file or the global RNGs"
    assert json.dumps(env.unwrapped.np_random.bit_generator.state) == env_rng, "load touched the env"


def test_sb3_generic_file_is_refused_then_converted_with_the_opt_in(model_file, tmp_path):
    from stable_baselines3.common.base_class import BaseAlgorithm

    from sb3_cq import ContinuousActionQ

    model, _ = model_file
    generic = tmp_path / "generic.zip"
    BaseAlgorithm.save(model, generic)  # SB3's own save: cloudpickled attributes
    with pytest.raises(UnsupportedFormatVersionError, match="version 0"):
        ContinuousActionQ.load(generic)
    converted = tmp_path / "converted.zip"
    ContinuousActionQ.load(generic, allow_pickle=True).save(converted)
    obs = np.random.default_rng(4).random((8, 16)).astype(np.float32)
    np.testing.assert_array_equal(ContinuousActionQ.load(converted).predict(obs)[0], model.predict(obs)[0])


def test_model_with_a_lambda_schedule_needs_the_opt_in_or_custom_objects(tmp_path):
    import wallfollow  # noqa: F401

    from sb3_cq import ContinuousActionQ

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", learning_rate=lambda p: 0.1 * p, seed=0)
    model.learn(50)
    with pytest.warns(UserWarning, match="pickled entry"):
        model.save(tmp_path / "lambda")
    with pytest.raises(UnsafeEntryError, match=r"data\['learning_rate'\]"):
        ContinuousActionQ.load(tmp_path / "lambda")
    loaded = ContinuousActionQ.load(
        tmp_path / "lambda", custom_objects={"learning_rate": 0.05, "lr_schedule": FloatSchedule(0.05)}
    )
    assert loaded.lr_schedule(1.0) == 0.05
    assert ContinuousActionQ.load(tmp_path / "lambda", allow_pickle=True).lr_schedule(0.5) == pytest.approx(
        0.05
    )


def test_failing_model_save_keeps_the_previous_model(model_file, tmp_path, monkeypatch):
    from sb3_cq import ContinuousActionQ

    model, path = model_file
    target = tmp_path / "caq.zip"
    target.write_bytes(path.read_bytes())
    fail_on_second_entry(monkeypatch)
    with pytest.raises(OSError, match="No space left"):
        model.learn(10, reset_num_timesteps=False).save(target)
    monkeypatch.undo()
    assert target.read_bytes() == path.read_bytes()
    assert ContinuousActionQ.load(target).num_timesteps == 300


def test_checkpoint_callback_writes_safe_files(tmp_path):
    import wallfollow  # noqa: F401
    from stable_baselines3.common.callbacks import CheckpointCallback

    from sb3_cq import ContinuousActionQ

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0)
    model.learn(200, callback=CheckpointCallback(100, str(tmp_path), name_prefix="caq"))
    files = sorted(tmp_path.glob("caq_*_steps.zip"))
    assert [f.name for f in files] == ["caq_100_steps.zip", "caq_200_steps.zip"]
    assert read_model_file(files[0]).data["num_timesteps"] == 100


def test_file_inflating_past_the_limit_is_refused_before_inflating(tmp_path, monkeypatch):
    path, _, _ = example(tmp_path)
    monkeypatch.setattr(ser, "MAX_UNCOMPRESSED_BYTES", 1_000)
    with pytest.raises(CorruptModelFileError, match=r"^\S+ declares [0-9,]+ bytes.*zip bomb"):
        read_model_file(path)


def test_loaded_model_saves_again_identically(model_file, tmp_path):
    from sb3_cq import ContinuousActionQ

    _, path = model_file
    again = tmp_path / "again.zip"
    ContinuousActionQ.load(path).save(again)  # env=None: a predict-only model saves too
    first, second = read_model_file(path), read_model_file(again)
    assert first.data.keys() == second.data.keys()
    extra_a, extra_b = first.params["policy"]["_extra_state"], second.params["policy"]["_extra_state"]
    assert extra_a.keys() == extra_b.keys()
    for key, value in extra_a.items():
        assert th.equal(value, extra_b[key]) if isinstance(value, th.Tensor) else value == extra_b[key], key


def test_resuming_exactly_with_another_number_of_envs_is_refused(model_file):
    import wallfollow  # noqa: F401
    from stable_baselines3.common.env_util import make_vec_env

    from sb3_cq import ContinuousActionQ

    _, path = model_file
    with pytest.raises(ValueError, match="saved with n_envs=1 and the env has n_envs=2"):
        ContinuousActionQ.load(path, env=make_vec_env("WallFollowing-v1", n_envs=2), force_reset=False)
    model = ContinuousActionQ.load(path, env=make_vec_env("WallFollowing-v1", n_envs=2))  # fresh episodes
    assert model.n_envs == 2 and model.policy.learner.n_robots == 2


def test_object_whose_class_changed_its_parameters_is_refused_with_advice():
    entry = encode_value(StepReflex())
    entry["params"]["renamed_in_a_later_version"] = 1
    with pytest.raises(WrongFormatError, match=r"another version of .*custom_objects"):
        decode_value(entry, where="data['reflex']")


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_new_file_gets_the_umask_mode_like_any_file(tmp_path, umask):
    old = os.umask(umask)
    try:
        write_model_file(tmp_path / "new.zip", {"a": 1}, {})
    finally:
        os.umask(old)
    assert ((tmp_path / "new.zip").stat().st_mode & 0o777) == 0o666 & ~umask
