"""Classes named by a model file, bounded messages and paths from a file (issue 21, item 6).

load() calls only classes with get_params() (and the policy class once it is known to be an ITPMPolicy);
a class that builds an object which cannot report its parameters gets a named error; every ModelFileError
message is bounded; tensorboard_log is not read from the file.
"""

from __future__ import annotations

import pytest
from corridor import make_corridor
from test_model_file_attacks import with_data

from sb3_cq import ContinuousActionQ
from sb3_cq import serialization as ser
from sb3_cq.common.validation import brief
from sb3_cq.serialization import ModelFileError, UnsafeEntryError, WrongFormatError
from sb3_cq.serialization.errors import MAX_MESSAGE_CHARS

NO_GET_PARAMS = {
    "wallfollow.env:WallFollowingEnv": ("wallfollow.env", "WallFollowingEnv"),
    "sb3_cq.caq.caq:ContinuousActionQ": ("sb3_cq.caq.caq", "ContinuousActionQ"),
    "sb3_cq.tools.watch:FrameStream": ("sb3_cq.tools.watch", "FrameStream"),
}


@pytest.fixture(scope="module")
def valid_file(tmp_path_factory):
    model = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=0).learn(300)
    path = tmp_path_factory.mktemp("classes") / "valid.zip"
    model.save(path)
    return path


def _class_tag(name: str) -> dict:
    return {":sb3_cq:": "class", ":type:": "<class 'type'>", "cls": name}


def _object_tag(name: str, params: dict) -> dict:
    return {":sb3_cq:": "object", ":type:": "<class 'object'>", "cls": name, "params": params}


def _set(key, value):
    def change(data):
        data[key] = value

    return change


@pytest.fixture
def calls(monkeypatch):
    """Records every call of the classes without get_params() (their __init__ raises if reached)."""
    import importlib

    seen = []
    for name, (module, qualname) in NO_GET_PARAMS.items():
        cls = getattr(importlib.import_module(module), qualname)
        if qualname == "ContinuousActionQ":
            continue  # load builds the model itself: read_model_file below shows the tag never gets that far

        def record(self, *args, _name=name, **kwargs):
            seen.append(_name)
            raise AssertionError(f"{_name} was called")

        monkeypatch.setattr(cls, "__init__", record)
    return seen


@pytest.mark.parametrize("name", sorted(NO_GET_PARAMS))
@pytest.mark.parametrize("key", ["reflex", "learning_rate", "lr_schedule"])
def test_a_class_without_get_params_is_refused_before_anything_calls_it(valid_file, calls, name, key):
    bad = with_data(valid_file, _set(key, _class_tag(name)))
    with pytest.raises(
        UnsafeEntryError, match=rf"entry data\['{key}'\]: class '{name}' has no get_params\(\)"
    ):
        ser.read_model_file(bad)  # refused while decoding: nothing is built from the file yet
    with pytest.raises(UnsafeEntryError, match="has no get_params"):
        ContinuousActionQ.load(bad, env=make_corridor())
    assert calls == []


@pytest.mark.parametrize("name", sorted(NO_GET_PARAMS))
def test_a_policy_class_that_is_not_an_itpm_policy_is_refused_before_it_is_called(valid_file, calls, name):
    bad = with_data(valid_file, _set("policy_class", _class_tag(name)))
    with pytest.raises(WrongFormatError, match="is not an ITPMPolicy"):
        ContinuousActionQ.load(bad, env=make_corridor())
    assert calls == []


def test_a_reflex_class_in_place_of_a_reflex_object_is_refused(valid_file):
    bad = with_data(valid_file, _set("reflex", _class_tag("sb3_cq.reflexes.gym_tasks:PendulumReflex")))
    with pytest.raises(ModelFileError, match=r"'reflex' is .*expected a reflex object"):
        ContinuousActionQ.load(bad)


def test_an_abstract_reflex_base_gets_a_named_error_not_an_attribute_error(valid_file):
    bad = with_data(valid_file, _set("reflex", _object_tag("sb3_cq.reflexes.gym_tasks:GymReflex", {})))
    with pytest.raises(
        WrongFormatError, match=r"GymReflex\(\*\*\{\}\) built an object whose get_params\(\) raises"
    ):
        ContinuousActionQ.load(bad, env=make_corridor())


def test_a_60000_dimension_grid_reflex_gets_a_bounded_message(valid_file):
    params = {
        "base_class": "sb3_cq.reflexes.gym_tasks:PendulumReflex",
        "base_params": {},
        "low": [-1.0] * 60_000,
        "high": [1.0] * 60_000,
        "n_per_dim": 2,
    }
    bad = with_data(valid_file, _set("reflex", _object_tag("sb3_cq.wrappers.action_grid:GridReflex", params)))
    with pytest.raises(WrongFormatError, match="GridReflex") as error:
        ContinuousActionQ.load(bad)
    assert len(str(error.value)) < 1_000  # the parameters are quoted in 200 characters, the cause in 500


def test_every_model_file_error_message_is_bounded():
    for cls in (ModelFileError, UnsafeEntryError, WrongFormatError, ser.CorruptModelFileError):
        message = str(cls("x" * 1_000_000))
        assert len(message) <= MAX_MESSAGE_CHARS + 50
        assert message.endswith("(998,000 more characters cut)")
    assert str(WrongFormatError("short")) == "short"


def test_brief_names_an_object_whose_repr_raises_and_cuts_long_ones():
    class Broken:
        def __repr__(self) -> str:
            raise AttributeError("_params")

    assert (
        brief(Broken()) == "<test_brief_names_an_object_whose_repr_raises_and_cuts_long_ones.<locals>.Broken"
        " object (its repr raised AttributeError)>"
    )
    assert brief("y" * 10_000) == repr("y" * 10_000)[:200] + "... (10,002 characters)"


def test_the_files_tensorboard_log_is_not_used_unless_passed_again(valid_file, tmp_path):
    chosen_by_file = tmp_path / "chosen-by-the-file"
    bad = with_data(valid_file, _set("tensorboard_log", str(chosen_by_file)))
    model = ContinuousActionQ.load(bad, env=make_corridor())
    assert model.tensorboard_log is None
    model.learn(50, reset_num_timesteps=False)
    assert not chosen_by_file.exists()
    mine = tmp_path / "mine"
    model = ContinuousActionQ.load(bad, env=make_corridor(), tensorboard_log=str(mine))
    assert model.tensorboard_log == str(mine)
    model.learn(50, reset_num_timesteps=False)
    assert mine.is_dir() and any(mine.iterdir())
    assert not chosen_by_file.exists()


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("sb3_cq.reflexes:PendulumReflex", "sb3_cq.reflexes.gym_tasks"),
        ("sb3_cq.reflexes:CartPoleReflex", "sb3_cq.reflexes.gym_tasks"),
    ],
)
def test_a_file_written_before_the_folders_reads_its_reflex_from_the_new_module(valid_file, old, new):
    # 0.2.0 and earlier wrote sb3_cq.reflexes:PendulumReflex (a module then, a package now): MOVED_MODULES
    old_file = with_data(valid_file, _set("reflex", _object_tag(old, {})))
    reflex = ser.read_model_file(old_file).data["reflex"]
    assert type(reflex).__module__ == new and type(reflex).__name__ == old.split(":")[1]


def test_only_the_moved_modules_are_translated(valid_file):
    # a name that never existed under the old layout is not guessed at: refused as any unknown module is
    bad = with_data(valid_file, _set("reflex", _object_tag("sb3_cq.gym_tasks:PendulumReflex", {})))
    with pytest.raises(WrongFormatError, match=r"cannot import module 'sb3_cq\.gym_tasks'"):
        ser.read_model_file(bad)
