"""GridActionWrapper and GridReflex (sb3_cq.wrappers.action_grid): a Box(n) action space as a Discrete grid,
so that CAQ's discrete mode learns on several commands (LunarLanderContinuous-v3's main and lateral
engine)."""

from __future__ import annotations

import itertools
import json
import pickle

import gymnasium as gym
import numpy as np
import pytest

from sb3_cq import ContinuousActionQ
from sb3_cq.reflexes.gym_tasks import LunarLanderReflex
from sb3_cq.wrappers.action_grid import (
    MAX_GRID_ACTIONS,
    GridActionWrapper,
    GridReflex,
    grid_index,
    grid_points,
)

LUNAR = "LunarLanderContinuous-v3"
LOWS = [-2.0, 0.0, -1.0, 3.0]
HIGHS = [2.0, 1.0, 0.5, 4.0]


class FixedAction:
    """A value-object reflex returning ``action`` for every observation (a batch: one per row)."""

    def __init__(self, action: list[float]) -> None:
        self.action = list(action)

    def get_params(self) -> dict:
        return {"action": self.action}

    def __call__(self, observation):
        obs = np.asarray(observation)
        a = np.asarray(self.action, dtype=np.float32)
        return np.tile(a, (obs.shape[0], 1)) if obs.ndim == 2 else a


class BoxEnv(gym.Env):
    """Observations Box(3) of zeros; records every action it executes."""

    def __init__(self, low, high, dtype=np.float32):
        self.action_space = gym.spaces.Box(np.asarray(low, dtype), np.asarray(high, dtype), dtype=dtype)
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.executed: list[np.ndarray] = []

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(3, np.float32), {}

    def step(self, action):
        self.executed.append(np.array(action))
        return np.zeros(3, np.float32), 0.0, False, False, {}


def _wrapper(low, high, n_per_dim=5, **kwargs):
    reflex = kwargs.pop("reflex", FixedAction(list(low)))
    return GridActionWrapper(BoxEnv(low, high, **kwargs), n_per_dim=n_per_dim, reflex=reflex)


# ------------------------------------------------------------------------------------------------
# the grid
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("n_per_dim", "dims"), [(2, 1), (3, 2), (5, 1), (5, 2), (4, 3), (5, 4)])
def test_index_k_is_the_row_major_grid_point(n_per_dim, dims):
    low, high = np.array(LOWS[:dims]), np.array(HIGHS[:dims])
    points = grid_points(low, high, n_per_dim)
    digits = list(itertools.product(range(n_per_dim), repeat=dims))  # dimension 0 slowest
    assert points.shape == (n_per_dim**dims, dims) == (len(digits), dims)
    for k, j in enumerate(digits):
        np.testing.assert_allclose(points[k], low + (high - low) * np.array(j) / (n_per_dim - 1), rtol=1e-12)
    assert np.array_equal(points[0], low) and np.array_equal(points[-1], high)  # the bounds exactly
    np.testing.assert_array_equal(grid_index(points, low, high, n_per_dim), np.arange(len(points)))
    # anything nearer to a point than half a step in each dimension maps to that point
    step = (high - low) / (n_per_dim - 1)
    rng = np.random.default_rng(0)
    jitter = rng.uniform(-0.49, 0.49, points.shape) * step
    inside = np.clip(points + jitter, low, high)
    np.testing.assert_array_equal(grid_index(inside, low, high, n_per_dim), np.arange(len(points)))


@pytest.mark.parametrize(("n_per_dim", "dims"), [(2, 2), (3, 1), (5, 2), (4, 3)])
def test_the_wrapper_executes_the_grid_point_of_each_index(n_per_dim, dims):
    env = _wrapper(LOWS[:dims], HIGHS[:dims], n_per_dim)
    assert env.action_space == gym.spaces.Discrete(n_per_dim**dims)
    env.reset(seed=0)
    low, high = np.array(LOWS[:dims]), np.array(HIGHS[:dims])
    for k, j in enumerate(itertools.product(range(n_per_dim), repeat=dims)):
        env.step(np.int64(k))
        executed = env.unwrapped.executed[-1]
        expected = (low + (high - low) * np.array(j) / (n_per_dim - 1)).astype(np.float32)
        assert executed.dtype == np.float32 and env.unwrapped.action_space.contains(executed)
        np.testing.assert_array_equal(executed, expected)
        assert env.index_of(executed) == k


def test_lunar_lander_indices_read_as_main_then_lateral():
    env = _wrapper([-1.0, -1.0], [1.0, 1.0])
    assert env.action(0).tolist() == [-1.0, -1.0]
    assert env.action(1).tolist() == [-1.0, -0.5]  # the last dimension varies fastest
    assert env.action(5).tolist() == [-0.5, -1.0]
    assert env.action(12).tolist() == [0.0, 0.0]
    assert env.action(24).tolist() == [1.0, 1.0]


# ------------------------------------------------------------------------------------------------
# GridReflex
# ------------------------------------------------------------------------------------------------


def test_grid_reflex_picks_the_nearest_grid_point():
    low, high = LOWS[:3], HIGHS[:3]
    points = grid_points(low, high, 4)
    rng = np.random.default_rng(1)
    for a in rng.uniform(low, high, (40, 3)):
        reflex = GridReflex.from_reflex(FixedAction(a.tolist()), low, high, 4)
        index = reflex(np.zeros(3))
        assert type(index) is int
        assert index == int(np.argmin(((points - a) ** 2).sum(axis=1)))  # the Euclidean nearest
        assert np.all(np.abs(points[index] - a) <= (np.array(high) - np.array(low)) / 6 + 1e-6)  # half a step
        batch = reflex(np.zeros((3, 3)))
        assert batch.dtype == np.int64 and batch.tolist() == [index] * 3


def test_grid_reflex_is_the_lunar_lander_reflexs_own_action():
    base = LunarLanderReflex()
    reflex = GridReflex.from_reflex(base, [-1.0, -1.0], [1.0, 1.0], 5)
    points = grid_points([-1.0, -1.0], [1.0, 1.0], 5)
    rng = np.random.default_rng(2)
    obs = rng.normal(0.0, 0.3, (200, 8))
    obs[:, 6:] = rng.integers(0, 2, (200, 2))
    indices = reflex(obs)
    assert indices.dtype == np.int64 and indices.shape == (200,)
    np.testing.assert_array_equal(points[indices], base(obs))  # exactly: the reflex acts on the grid
    assert len(set(indices.tolist())) > 3
    assert [reflex(o) for o in obs[:20]] == indices[:20].tolist()


def test_grid_reflex_is_a_plain_data_value_object():
    reflex = GridReflex.from_reflex(LunarLanderReflex(spin_gain=0.5), [-1.0, -1.0], [1.0, 1.0], 5)
    params = reflex.get_params()
    assert json.loads(json.dumps(params)) == params
    assert params["base_class"] == "sb3_cq.reflexes.gym_tasks:LunarLanderReflex"
    assert params["base_params"] == LunarLanderReflex(spin_gain=0.5).get_params()
    rebuilt = type(reflex)(**params)
    assert rebuilt == reflex and hash(rebuilt) == hash(reflex) and rebuilt.base == reflex.base
    assert pickle.loads(pickle.dumps(reflex)) == reflex
    assert reflex != GridReflex.from_reflex(LunarLanderReflex(), [-1.0, -1.0], [1.0, 1.0], 5)
    assert reflex != GridReflex.from_reflex(LunarLanderReflex(spin_gain=0.5), [-1.0, -1.0], [1.0, 1.0], 3)
    assert "LunarLanderReflex(" in repr(reflex) and "n_per_dim=5" in repr(reflex)
    # a reflex class of the user's (outside sb3_cq) pickles too: pickle stores the object itself
    own = GridReflex.from_reflex(FixedAction([0.1, 0.2]), [0.0, 0.0], [1.0, 1.0], 3)
    assert pickle.loads(pickle.dumps(own)) == own


def test_a_model_file_rebuilds_the_grid_reflex_and_refuses_a_tampered_base_class():
    from sb3_cq.serialization import UnsafeEntryError, decode_value, encode_value

    reflex = GridReflex.from_reflex(LunarLanderReflex(), [-1.0, -1.0], [1.0, 1.0], 5)
    entry = encode_value(reflex)
    assert decode_value(json.loads(json.dumps(entry))) == reflex
    entry["params"]["base_class"] = "subprocess:Popen"
    with pytest.raises(UnsafeEntryError, match="'subprocess:Popen' is outside what load may import"):
        decode_value(entry)


# ------------------------------------------------------------------------------------------------
# bad inputs
# ------------------------------------------------------------------------------------------------


def test_refuses_a_non_box_action_space():
    env = gym.make("CartPole-v1")
    with pytest.raises(TypeError, match="GridActionWrapper needs a Box action space, got Discrete"):
        GridActionWrapper(env, reflex=FixedAction([0.0]))


def test_refuses_unbounded_and_empty_boxes():
    with pytest.raises(ValueError, match="a grid needs finite bounds in every action dimension"):
        _wrapper([-1.0, -np.inf], [1.0, 1.0])
    with pytest.raises(ValueError, match="a grid needs finite bounds in every action dimension"):
        _wrapper([-1.0], [np.inf])
    with pytest.raises(ValueError, match="a grid needs low < high in every action dimension"):
        _wrapper([-1.0, 0.0], [1.0, 0.0])


def test_refuses_other_box_shapes_and_dtypes():
    base = BoxEnv([-1.0], [1.0])
    base.action_space = gym.spaces.Box(-1.0, 1.0, (2, 2), np.float32)
    with pytest.raises(ValueError, match=r"needs a 1-D Box action space .*got shape \(2, 2\)"):
        GridActionWrapper(base, reflex=FixedAction([0.0]))
    with pytest.raises(ValueError, match="needs a floating-point Box, got dtype int64"):
        _wrapper([-1, -1], [1, 1], dtype=np.int64)


@pytest.mark.parametrize(
    ("n_per_dim", "error", "message"),
    [
        (1, ValueError, "n_per_dim must be at least 2"),
        (0, ValueError, "n_per_dim must be at least 2"),
        (2.5, TypeError, r"n_per_dim must be an int >= 2, got 2.5 \(float\)"),
        (5.0, TypeError, r"n_per_dim must be an int >= 2, got 5.0 \(float\)"),
        (True, TypeError, r"n_per_dim must be an int >= 2, got True \(bool\)"),
        ("5", TypeError, r"n_per_dim must be an int >= 2, got '5' \(str\)"),
        (None, TypeError, r"n_per_dim must be an int >= 2, got None"),
    ],
)
def test_refuses_a_bad_n_per_dim(n_per_dim, error, message):
    with pytest.raises(error, match=message):
        _wrapper([-1.0, -1.0], [1.0, 1.0], n_per_dim)


def test_refuses_a_grid_with_too_many_actions():
    assert MAX_GRID_ACTIONS == 1024
    _wrapper([-1.0] * 2, [1.0] * 2, 32)  # 1024 actions: the largest allowed
    with pytest.raises(
        ValueError, match="33 values in each of 2 action dimensions has 1089 actions, more than 1024"
    ):
        _wrapper([-1.0] * 2, [1.0] * 2, 33)
    with pytest.raises(ValueError, match=r"has 3125 actions, more than 1024 .*use a smaller n_per_dim"):
        _wrapper([-1.0] * 5, [1.0] * 5, 5)


def test_refuses_a_reflex_that_is_not_a_value_object():
    with pytest.raises(TypeError, match=r"must be a callable value object .* with get_params"):
        _wrapper([-1.0], [1.0], reflex=lambda obs: np.zeros(1, np.float32))

    class Local(FixedAction):  # not module-level: a model file could not name it
        pass

    with pytest.raises(TypeError, match="must be a callable value object of a module-level class"):
        _wrapper([-1.0], [1.0], reflex=Local([0.0]))


def test_an_env_without_a_reflex_is_told_to_pass_one():
    with pytest.raises(
        ValueError, match=r"no registered id\) has no `reflex` .* pass the reflex to GridActionWrapper"
    ):
        GridActionWrapper(BoxEnv([-1.0], [1.0]))


def test_refuses_actions_outside_the_grid_and_reflex_actions_outside_the_box():
    env = _wrapper([-1.0, -1.0], [1.0, 1.0])
    for bad in (25, -1):
        with pytest.raises(ValueError, match=rf"action {bad} is outside Discrete\(25\)"):
            env.action(bad)
    for bad in (1.0, np.array([1, 2]), "3"):
        with pytest.raises(ValueError, match=r"takes one integer action of Discrete\(25\)"):
            env.action(bad)
    outside = GridReflex.from_reflex(FixedAction([0.0, 1.5]), [-1.0, -1.0], [1.0, 1.0], 5)
    with pytest.raises(ValueError, match=r"the action \[0.0, 1.5\] is outside the box"):
        outside(np.zeros(3))
    nan = GridReflex.from_reflex(FixedAction([0.0, float("nan")]), [-1.0, -1.0], [1.0, 1.0], 5)
    with pytest.raises(ValueError, match="is outside the box"):
        nan(np.zeros(3))
    short = GridReflex.from_reflex(FixedAction([0.0]), [-1.0, -1.0], [1.0, 1.0], 5)
    with pytest.raises(ValueError, match=r"returned shape \(1,\) for one observation, expected 2 values"):
        short(np.zeros(3))


def test_grid_reflex_refuses_bad_parameters():
    with pytest.raises(TypeError, match="base_params must be a dict"):
        GridReflex("sb3_cq.reflexes.gym_tasks:LunarLanderReflex", [0.1], [-1.0], [1.0], 5)
    with pytest.raises(ValueError, match="two vectors of one length"):
        GridReflex("sb3_cq.reflexes.gym_tasks:LunarLanderReflex", {}, [-1.0, -1.0], [1.0], 5)
    with pytest.raises(ValueError, match="is not of the form 'module:Class'"):
        GridReflex("LunarLanderReflex", {}, [-1.0, -1.0], [1.0, 1.0], 5)


# ------------------------------------------------------------------------------------------------
# CAQ on the wrapped LunarLanderContinuous-v3
# ------------------------------------------------------------------------------------------------


class Executed(gym.Wrapper):
    """Records (observation acted on, action executed) under the grid wrapper."""

    def __init__(self, env):
        super().__init__(env)
        self.pairs: list[tuple[np.ndarray, np.ndarray]] = []

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def step(self, action):
        self.pairs.append((self._obs, np.array(action)))
        obs, *rest = self.env.step(action)
        self._obs = obs
        return (obs, *rest)


@pytest.fixture
def lunar():
    pytest.importorskip("Box2D")
    from sb3_cq.zoo import hyperparameters, wrap_env

    env = wrap_env(gym.make(LUNAR), "caq", LUNAR)
    return env, hyperparameters("caq", LUNAR)


def test_the_zoo_entry_wraps_lunar_lander_in_a_5_by_5_grid(lunar):
    env, kwargs = lunar
    assert isinstance(env, GridActionWrapper) and env.n_per_dim == 5
    assert env.action_space == gym.spaces.Discrete(25) and env.base_reflex == LunarLanderReflex()
    assert kwargs["action_mode"] == "discrete" and kwargs["n_actions"] == 25
    assert "env_wrapper" not in kwargs and "n_timesteps" not in kwargs  # the zoo's own keys
    import yaml

    from benchmarks.runner.zoo import rl_zoo_entry
    from sb3_cq.zoo import config_file

    entry = yaml.safe_load(config_file("caq").read_text())[LUNAR]
    assert entry["n_timesteps"] == int(float(rl_zoo_entry("sac", LUNAR)["n_timesteps"]))  # RL Zoo's SAC


def test_caq_learns_saves_and_loads_on_the_grid(lunar, tmp_path):
    env, kwargs = lunar
    model = ContinuousActionQ(env=env, seed=0, **kwargs)
    assert model.reflex == env.reflex and isinstance(model.reflex, GridReflex)
    model.learn(300)
    assert model.policy.itpm.n_units >= 10
    model.save(tmp_path / "lunar.zip")
    loaded = ContinuousActionQ.load(tmp_path / "lunar.zip", env=env)
    assert loaded.reflex == model.reflex and loaded.reflex is not model.reflex
    obs, _ = env.reset(seed=7)
    for _ in range(30):
        action, _ = model.predict(obs, deterministic=True)
        assert loaded.predict(obs, deterministic=True)[0] == action
        obs, *_ = env.step(action)


def test_caq_starts_exactly_from_the_reflex(lunar):
    """Each new unit favours the reflex's grid index (section 2.1) and the base reflex acts on the grid: on
    an empty map ``predict`` executes the reflex's own action, and with a receptive field so small that
    every situation is new (a unit per step) every step of learning executes it, bit for bit."""
    _, kwargs = lunar
    base = LunarLanderReflex()
    env = GridActionWrapper(Executed(gym.make(LUNAR)))
    model = ContinuousActionQ(env=env, seed=0, **kwargs)
    obs, _ = env.reset(seed=5)
    for _ in range(50):
        index, _ = model.predict(obs, deterministic=True)
        np.testing.assert_array_equal(env.action(index), base(obs))
        obs, *_ = env.step(index)
    recorder = Executed(gym.make(LUNAR))
    env = GridActionWrapper(recorder)
    tiny = ContinuousActionQ(env=env, seed=0, **{**kwargs, "receptive_field": 1e-9})
    tiny.learn(400)
    assert tiny.policy.itpm.n_units >= 390 and len(recorder.pairs) == 400
    for obs, executed in recorder.pairs:
        np.testing.assert_array_equal(executed, base(obs))


def test_the_zoo_trains_caq_on_lunar_lander(tmp_path, monkeypatch):
    pytest.importorskip("Box2D")
    from sb3_cq.zoo import main

    monkeypatch.chdir(tmp_path)
    main(["train", "--algo", "caq", "--env", LUNAR, "-n", "400", "--eval-freq", "-1", "--seed", "0"])
    (path,) = tmp_path.glob(f"logs/caq/{LUNAR}_*/{LUNAR}.zip")
    model = ContinuousActionQ.load(path)
    assert model.action_space == gym.spaces.Discrete(25) and isinstance(model.reflex, GridReflex)
