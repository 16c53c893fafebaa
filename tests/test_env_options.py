"""Every keyword argument of WallFollowingEnv is checked at construction (issue 21, item 4).

Each hostile value of the issue gets a ValueError or an OptionTypeError naming the argument, the bound and
the value from the constructor itself, before anything is built: never a hang in reset(), a MemoryError,
an OverflowError or a raw TypeError.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the ids)
from wallfollow import ArenaError, WallFollowingEnv, load_arena
from wallfollow.options import (
    FLAGS,
    MAX_GRID_SIZE,
    MAX_WARMUP_SCANS,
    NUMBERS,
    OptionTypeError,
    check_env_kwargs,
)


def _refused(kwargs: dict, error: type[Exception], *parts: str) -> str:
    with pytest.raises(error) as caught:
        WallFollowingEnv(**{"sensing": "ideal", **kwargs})
    message = str(caught.value)
    for part in parts:
        assert part in message, (part, message)
    assert len(message) < 600
    return message


# the issue's cases: (kwargs, error, what the message must say)
ISSUE_CASES = [
    ({"warmup_scans": 10**9}, ValueError, ["warmup_scans", f"[0, {MAX_WARMUP_SCANS}]", "1000000000"]),
    ({"grid_size": 99999}, ValueError, ["grid_size", f"[3, {MAX_GRID_SIZE}]", "99999"]),
    ({"grid_size": 20001}, ValueError, ["grid_size", "20001"]),
    ({"grid_cell": 1e-300}, ValueError, ["grid_cell", "[0.001, 1] [m]", "1e-300"]),
    ({"r_plus": 1e300}, ValueError, ["r_plus", "(0, 50] [m]", "1e+300"]),
    ({"lane_reward": math.nan}, ValueError, ["lane_reward", "finite", "nan"]),
    ({"out_of_lane_reward": -math.inf}, ValueError, ["out_of_lane_reward", "finite", "-inf"]),
    ({"arena": None}, OptionTypeError, ["arena", "NoneType"]),
    ({"arena": 3}, OptionTypeError, ["arena", "int 3"]),
    ({"arena": b"room"}, OptionTypeError, ["arena", "bytes"]),
    ({"start_margin": "x"}, OptionTypeError, ["start_margin", "a real number", "str 'x'"]),
    ({"reflex": [1]}, OptionTypeError, ["reflex", "['paper', 'safe']", "list [1]"]),
    ({"follow_side": [1]}, OptionTypeError, ["follow_side", "['left', 'right']"]),
    ({"sensing": {}}, OptionTypeError, ["sensing", "['grid', 'ideal']"]),
    ({"continuous": "no"}, OptionTypeError, ["continuous", "True or False", "'no'"]),
    ({"sensor_noise": 1}, OptionTypeError, ["sensor_noise", "True or False"]),
    ({"grid_size": 33.0}, OptionTypeError, ["grid_size", "an int", "float 33.0"]),
    ({"grid_size": True}, OptionTypeError, ["grid_size", "bool"]),
    ({"grid_size": 34}, ValueError, ["grid_size", "odd", "34"]),
    ({"grid_size": 10**400}, ValueError, ["grid_size", "10**400"]),
    ({"r_plus": 10**400}, ValueError, ["r_plus", "10**400"]),
    ({"r_minus": 1.1, "r_plus": 1.1}, ValueError, ["r_minus < r_plus", "1.1"]),
    ({"start_margin": 0.31}, ValueError, ["start_margin", "(r_plus - r_minus) / 2", "0.31"]),
]


@pytest.mark.parametrize(
    ("kwargs", "error", "parts"), ISSUE_CASES, ids=[repr(c[0])[:40] for c in ISSUE_CASES]
)
def test_each_hostile_argument_is_refused_by_the_constructor_with_its_name_and_bound(kwargs, error, parts):
    _refused(kwargs, error, *parts)


def test_a_type_error_is_also_a_value_error():
    with pytest.raises(TypeError):
        WallFollowingEnv(grid_size="33")
    with pytest.raises(ValueError):  # what the constructor raised for such arguments before
        WallFollowingEnv(grid_size="33")


@pytest.mark.parametrize("name", sorted(NUMBERS))
def test_every_numeric_argument_refuses_values_past_its_bounds_nan_and_strings(name):
    bound = NUMBERS[name]
    below = bound.low - (1 if bound.integer else max(1e-9, abs(bound.low) * 1e-9))
    above = bound.high + (1 if bound.integer else max(1e-9, abs(bound.high) * 1e-9))
    edges = [bound.low] if bound.low_open else []
    edges += [bound.high] if bound.high_open else []
    for value in [below, above, *edges]:
        value = int(value) if bound.integer else float(value)
        _refused({name: value}, ValueError, name, bound.describe())
    if not bound.integer:
        _refused({name: math.nan}, ValueError, name, "finite")
        _refused({name: math.inf}, ValueError, name, "finite")
    _refused({name: "1"}, OptionTypeError, name, bound.describe())
    _refused({name: [1]}, OptionTypeError, name)


@pytest.mark.parametrize("name", FLAGS)
def test_every_flag_takes_only_bools(name):
    _refused({name: 1}, OptionTypeError, name, "True or False")
    _refused({name: "True"}, OptionTypeError, name, "True or False")
    env = WallFollowingEnv(sensing="ideal", **{name: np.bool_(False)})
    stored = env.sensors.noise if name == "sensor_noise" else getattr(env, name)
    assert stored is False


def test_an_unknown_argument_is_named_with_the_nearest_valid_one():
    message = _refused({"gird_size": 33}, OptionTypeError, "'gird_size'", "did you mean 'grid_size'?")
    assert "warmup_scans" in message  # the valid names are listed
    with pytest.raises(TypeError, match=r"unknown keyword argument.*'foo'"):
        gym.make("WallFollowing-v1", foo=1)


def test_numpy_numbers_are_accepted_as_python_numbers():
    env = WallFollowingEnv(
        sensing="ideal", grid_size=np.int64(35), r_plus=np.float32(1.25), warmup_scans=np.uint8(2)
    )
    assert type(env.grid_spec.size) is int and env.grid_spec.size == 35
    assert type(env.r_plus) is float and env.r_plus == pytest.approx(1.25)
    assert type(env.warmup_scans) is int and env.warmup_scans == 2


def test_the_largest_grid_and_warm_up_allowed_build_and_run():
    env = WallFollowingEnv(grid_size=MAX_GRID_SIZE, grid_cell=0.05, warmup_scans=MAX_WARMUP_SCANS)
    obs, _ = env.reset(seed=0)
    assert env.grid.shape == (MAX_GRID_SIZE, MAX_GRID_SIZE)
    assert np.all(np.isfinite(obs))


def test_the_smallest_cell_and_the_widest_lane_allowed_reset_and_step():
    env = WallFollowingEnv(grid_cell=0.001, r_plus=50.0)
    env.reset(seed=0)
    obs, reward, *_ = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs)) and math.isfinite(reward)


def test_the_checks_come_before_anything_is_built(monkeypatch):
    def built(*_args, **_kwargs):
        raise AssertionError("built before the arguments were checked")

    monkeypatch.setattr("wallfollow.env.GridSpec", built)
    monkeypatch.setattr("wallfollow.env.build_arena", built)
    with pytest.raises(ValueError, match="grid_size"):
        WallFollowingEnv(grid_size=99999)


def test_check_env_kwargs_refuses_unknown_names_before_anything_else():
    with pytest.raises(OptionTypeError, match="unknown keyword argument"):
        check_env_kwargs({}, {"x": 1})  # the known arguments are not even looked at


def test_a_dict_arena_is_accepted_and_gives_the_files_walls():
    room = load_arena("room")
    data = room.to_dict()
    env = WallFollowingEnv(arena=data, sensing="ideal")
    assert np.array_equal(env.arena.segments, room.segments)
    made = gym.make("WallFollowing-v1", arena=data)
    assert np.array_equal(made.unwrapped.arena.segments, room.segments)
    obs, _ = made.reset(seed=0)
    assert np.all(np.isfinite(obs))


def test_a_malformed_dict_arena_gets_an_arena_error():
    with pytest.raises(ArenaError, match="arena dict: missing key 'walls'"):
        WallFollowingEnv(arena={"obstacles": []})
    with pytest.raises(ArenaError, match="not closed"):
        WallFollowingEnv(arena={"walls": [[0, 0], [6, 0], [6, 5], [0, 5]]})
