"""The crude reflexes for standard Gymnasium tasks (sb3_cq.reflexes.gym_tasks) and their benchmark script."""

from __future__ import annotations

import inspect
import pickle
import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import sb3_cq
from sb3_cq import ContinuousActionQ
from sb3_cq.common.validation import action_values, check_reflex, check_spaces, reflex_to_index
from sb3_cq.reflexes.gym_tasks import (
    REFLEXES,
    CartPoleReflex,
    LunarLanderReflex,
    MountainCarReflex,
    PendulumReflex,
    reflex_for,
)

ROOT = Path(__file__).resolve().parents[1]
ENV_IDS = list(REFLEXES)
BOX2D = "LunarLanderContinuous-v3"


def make_env(env_id: str) -> gym.Env:
    if env_id == BOX2D:
        with warnings.catch_warnings():  # Box2D's SWIG bindings warn on import under Python 3.11+
            warnings.simplefilter("ignore", DeprecationWarning)
            pytest.importorskip("Box2D")
    return gym.make(env_id)


def sample_observations(env: gym.Env, n: int, seed: int = 0) -> np.ndarray:
    """Observations met along random episodes (not the space's uniform samples: LunarLander's are huge)."""
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = []
    while len(out) < n:
        out.append(obs)
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            obs, _ = env.reset()
    return np.asarray(out)


def test_registry_and_reflex_for():
    assert set(REFLEXES) == {"Pendulum-v1", "MountainCarContinuous-v0", BOX2D, "CartPole-v1"}
    for env_id, cls in REFLEXES.items():
        assert cls.env_id == env_id and reflex_for(env_id) == cls()
        assert gym.spec(env_id) is not None  # a real id of the installed Gymnasium
    assert reflex_for("Pendulum-v1", pump_torque=2.0) == PendulumReflex(pump_torque=2.0)
    with pytest.raises(ValueError, match=r"no reflex for env id 'Acrobot-v1'.*CartPole-v1.*Pendulum-v1"):
        reflex_for("Acrobot-v1")
    assert sb3_cq.reflex_for is reflex_for and sb3_cq.REFLEXES is REFLEXES


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_picklable_and_rebuilt_equal_from_params(env_id):
    reflex = REFLEXES[env_id]()
    params = reflex.get_params()
    assert all(type(v) in (int, float, str, bool) for v in params.values())
    rebuilt = type(reflex)(**params)
    assert rebuilt == reflex and hash(rebuilt) == hash(reflex) and repr(rebuilt) == repr(reflex)
    public = {name: getattr(sb3_cq, name) for name in sb3_cq.__all__}  # imported on first use (PEP 562)
    assert eval(repr(reflex), public) == reflex  # the repr is the constructor call
    copy = pickle.loads(pickle.dumps(reflex))
    assert copy == reflex and copy.get_params() == params
    other = type(reflex)(**{next(iter(params)): next(iter(params.values())) / 2})
    assert other != reflex and reflex != object()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_single_and_batch_actions_lie_in_the_action_space(env_id):
    env = make_env(env_id)
    reflex = REFLEXES[env_id]()
    obs = sample_observations(env, 64)
    batch = reflex(obs)
    space = env.action_space
    if isinstance(space, gym.spaces.Discrete):
        assert batch.dtype == np.int64 and batch.shape == (64,)
    else:
        assert batch.dtype == np.float32 and batch.shape == (64, *space.shape)
        # on the 5-point grid of the action space: each component maps exactly to one of CAQ's actions
        grid = np.linspace(space.low, space.high, 5)
        assert np.isclose(batch[:, :, None], grid.T[None]).any(axis=2).all()
    for o, b in zip(obs, batch, strict=True):
        single = reflex(o)
        assert space.contains(single), (o, single)
        if isinstance(space, gym.spaces.Discrete):
            assert isinstance(single, int) and single == b
        else:
            assert single.dtype == np.float32 and single.shape == space.shape
            np.testing.assert_array_equal(single, b)
    np.testing.assert_array_equal(reflex(obs.astype(np.float64)), batch)  # any float dtype
    env.close()


BAD_PARAMS = [
    (PendulumReflex, {"pump_torque": 0.0}, r"pump_torque must be a finite number in \(0.0, 2.0\]"),
    (PendulumReflex, {"hold_torque": 3.0}, "hold_torque"),
    (PendulumReflex, {"catch_angle_deg": float("nan")}, "catch_angle_deg"),
    (PendulumReflex, {"damping": -1}, "damping"),
    (PendulumReflex, {"damping": "0.3"}, r"damping must be a finite number, got '0.3' \(str\)"),
    (MountainCarReflex, {"push": 1.5}, "push"),
    (MountainCarReflex, {"push": True}, "push"),
    (LunarLanderReflex, {"descent_speed": 0}, "descent_speed"),
    (LunarLanderReflex, {"spin_gain": float("inf")}, "spin_gain"),
    (LunarLanderReflex, {"deadband": -0.1}, "deadband"),
    (CartPoleReflex, {"lead": -2.0}, "lead"),
    (CartPoleReflex, {"lead": None}, "lead"),
]


@pytest.mark.parametrize(("cls", "params", "message"), BAD_PARAMS)
def test_invalid_params_raise(cls, params, message):
    with pytest.raises(ValueError, match=message):
        cls(**params)


def test_the_constructors_signatures_are_their_tables():
    # the parameters, defaults and annotations as the constructors were written out before the tables
    # (sb3_cq.reflexes.protocol.ReflexParams._DEFAULTS): positional or keyword, in this order
    assert str(inspect.signature(PendulumReflex)) == (
        "(pump_torque: 'float' = 1.0, hold_torque: 'float' = 2.0, catch_angle_deg: 'float' = 30.0, "
        "damping: 'float' = 0.3) -> 'None'"
    )
    assert str(inspect.signature(MountainCarReflex)) == "(push: 'float' = 1.0) -> 'None'"
    assert str(inspect.signature(CartPoleReflex)) == "(lead: 'float' = 2.0) -> 'None'"
    assert PendulumReflex(0.5, damping=0.1).get_params() == {
        "pump_torque": 0.5, "hold_torque": 2.0, "catch_angle_deg": 30.0, "damping": 0.1,
    }  # fmt: skip
    assert PendulumReflex(catch_angle_deg=60.0)._cos_catch == pytest.approx(0.5)
    with pytest.raises(TypeError, match=r"LunarLanderReflex\(\) got an unexpected keyword argument 'gain'"):
        LunarLanderReflex(gain=1.0)
    with pytest.raises(TypeError, match=r"CartPoleReflex\(\) multiple values for argument 'lead'"):
        CartPoleReflex(1.0, lead=2.0)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_wrong_observations_raise(env_id):
    reflex = REFLEXES[env_id]()
    d = reflex.obs_dim
    for shape in [(d + 1,), (d - 1,), (2, d + 1), (1, 1, d), ()]:
        with pytest.raises(ValueError, match=re.escape(f"expects an observation of shape ({d},)")):
            reflex(np.zeros(shape))
    with pytest.raises(ValueError, match="NaN or inf"):
        reflex(np.full(d, np.nan))
    with pytest.raises(ValueError, match="numeric"):
        reflex(np.array(["a"] * d))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_passes_check_reflex_for_the_env_spaces(env_id):
    env = make_env(env_id)
    reflex = REFLEXES[env_id]()
    if env.action_space.shape in ((), (1,)):
        actions = action_values(env.action_space, 2 if env_id == "CartPole-v1" else 5)
        check_reflex(reflex, env.observation_space, env.action_space, actions)
        # every action of the reflex is exactly one of CAQ's discrete actions (its 5-point grid)
        for o in sample_observations(env, 50):
            out = reflex(o)
            index = reflex_to_index(out, env.action_space, actions)
            assert np.isclose(float(np.asarray(out).reshape(-1)[0]), actions[index])
    else:  # LunarLander's Box(2): CAQ takes it as a 5 x 5 grid of discrete actions (wrappers.action_grid)
        with pytest.raises(ValueError, match=r"shape \(1,\).*GridActionWrapper"):
            check_spaces(env.observation_space, env.action_space, "continuous", 5)
        assert env.action_space.contains(reflex((env.observation_space.low + env.observation_space.high) / 2))
        grid = sb3_cq.GridActionWrapper(env)
        actions = action_values(grid.action_space, 25)
        check_reflex(grid.reflex, env.observation_space, grid.action_space, actions)
        # every action of the reflex is exactly one of the grid's points
        for o in sample_observations(env, 50):
            np.testing.assert_array_equal(grid.action(grid.reflex(o)), reflex(o))
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_return_lies_in_the_stated_score_range(env_id):
    """The mean over 10 of the benchmark's seeded episodes lies in the range the docstring states."""
    env = make_env(env_id)
    reflex = REFLEXES[env_id]()
    low, high = type(reflex).SCORE_RANGE
    assert f"[{low:g}, {high:g}]" in type(reflex).__doc__
    returns = []
    for seed in range(1000, 1010):
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(reflex(obs))
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    env.close()
    assert low <= np.mean(returns) <= high, returns


@pytest.mark.parametrize(
    ("env_id", "receptive_field"),
    # k_r in observation units: Pendulum's (cos θ, sin θ, θ̇ in [-8, 8]); MountainCar's position spans
    # [-1.2, 0.6] while its velocity stays within ±0.07, so the map resolves positions only
    [("Pendulum-v1", 0.5), ("MountainCarContinuous-v0", 0.05)],
)
def test_caq_learns_with_the_reflex(env_id, receptive_field, tmp_path):
    reflex = reflex_for(env_id)
    model = ContinuousActionQ("ITPMPolicy", env_id, reflex=reflex, receptive_field=receptive_field, seed=0)
    assert model.reflex is reflex
    model.learn(300)
    assert model.num_timesteps == 300
    n_units = model.policy.itpm.n_units
    assert n_units >= 1
    # outside every receptive field the reflex acts: an empty region of the map gives the reflex's action
    obs = model.observation_space.sample()
    action, _ = model.predict(obs, deterministic=True)
    assert model.action_space.contains(action)
    model.save(tmp_path / "model.zip")  # the reflex is stored as its class name and plain params
    loaded = ContinuousActionQ.load(tmp_path / "model.zip")
    assert loaded.reflex == reflex and type(loaded.reflex) is type(reflex)
    assert loaded.policy.itpm.n_units == n_units


def test_benchmark_script_runs_and_the_readme_table_is_its_output(tmp_path):
    from benchmarks.scripts import gym_reflexes

    text = gym_reflexes.main(["--episodes", "2", "--envs", "CartPole-v1", "--out", str(tmp_path / "r.md")])
    assert (tmp_path / "r.md").read_text() == text
    assert "| CartPole-v1 | `CartPoleReflex(lead=2.0)` | 500.0 ± 0.0 |" in text
    assert "random (lower reference)" in text and "--episodes 2" in text
    committed = (ROOT / "benchmarks" / "results" / "gym_reflexes.md").read_text()
    table = committed[committed.index("| env |") :].split("\n\n")[0].strip()
    assert table.count("\n") >= 8 and table in (ROOT / "docs" / "gym-tasks.md").read_text()
