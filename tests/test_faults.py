"""Faults during learn(): an exception from the env or a callback propagates and leaves the model consistent.

"Consistent" is tested in the strongest form available: after the exception the model predicts, saves and
loads, its map keeps every invariant, and learning on from where it stopped reaches exactly the state of a
run that never failed (the failing env step never happened, so nothing is lost or counted twice).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from stable_baselines3.common.callbacks import BaseCallback

from sb3_cq import ContinuousActionQ

TOTAL = 400  # [steps]
FAULT_AT = 260  # [steps] just after the first episode ended (250), so an episode is in progress
VARIANTS = [
    ("continuous", "discounted", "WallFollowing-v1"),
    ("continuous", "average", "WallFollowing-v1"),
    ("discrete", "discounted", "WallFollowingDiscrete-v1"),
    ("discrete", "average", "WallFollowingDiscrete-v1"),
]
IDS = [f"{a}-{r}" for a, r, _ in VARIANTS]


class EnvFault(Exception):
    """Raised by the env wrapper (a sensor driver failing, a simulator crash)."""


class CallbackFault(Exception):
    """Raised by a user's callback."""


class FailOnce(gym.Wrapper):
    """Raise ``error`` instead of stepping, once, at the given step (the wrapped env does not move)."""

    def __init__(self, env: gym.Env, at_step: int | None, error: BaseException) -> None:
        super().__init__(env)
        self.at_step, self.error, self.steps = at_step, error, 0

    def step(self, action):
        self.steps += 1
        if self.steps == self.at_step:
            raise self.error
        return self.env.step(action)


class RaiseAt(BaseCallback):
    """Raise ``error`` from on_step at the given model step."""

    def __init__(self, at_step: int, error: BaseException) -> None:
        super().__init__()
        self.at_step, self.error = at_step, error

    def _on_step(self) -> bool:
        if self.num_timesteps == self.at_step:
            raise self.error
        return True


def make_model(env_id, action_mode, reward_mode, fault_at=None, error=None):
    env = FailOnce(gym.make(env_id), fault_at, error or EnvFault("simulator crashed"))
    epsilon = 0.2 if action_mode == "discrete" else 0.0
    return ContinuousActionQ(
        "ITPMPolicy", env, action_mode=action_mode, reward_mode=reward_mode, exploration_rate=epsilon, seed=3
    )


def state_of(model):
    return {k: np.asarray(v).copy() for k, v in model.policy.learner.get_state().items()}


def assert_same(a, b):
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def assert_map_consistent(model):
    itpm = model.policy.itpm
    n = itpm.n_units
    assert np.isfinite(itpm.positions).all() and np.isfinite(itpm.q_values).all()
    assert ((itpm.traces >= 0) & (itpm.traces <= 1)).all()
    assert all(0 <= i < j < n for i, j in itpm.edges) and len(itpm.edges) == itpm.n_edges
    assert all(i in itpm.neighbors(j) for i in range(n) for j in itpm.neighbors(i))
    assert 0 <= model.policy.learner.unit < n, "no current (unit, action) pair to continue from"


def assert_usable(model, tmp_path):
    """It predicts, saves and loads (the loaded copy predicts the same)."""
    obs = np.random.default_rng(0).random((8, 16)).astype(np.float32)
    actions, _ = model.predict(obs, deterministic=True)
    assert all(model.action_space.contains(a) for a in actions)
    model.save(tmp_path / "after_fault")
    loaded = ContinuousActionQ.load(tmp_path / "after_fault")
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], actions)
    assert_same(state_of(loaded), state_of(model))


@pytest.fixture(scope="module")
def straight():
    """The runs that never fail, one per variant."""
    return {f"{a}-{r}": state_of(make_model(env_id, a, r).learn(TOTAL)) for a, r, env_id in VARIANTS}


@pytest.mark.parametrize(("action_mode", "reward_mode", "env_id"), VARIANTS, ids=IDS)
@pytest.mark.parametrize(
    "error", [EnvFault("simulator crashed"), KeyboardInterrupt()], ids=["error", "ctrl-c"]
)
def test_env_exception_propagates_and_learning_continues_exactly(
    tmp_path, straight, action_mode, reward_mode, env_id, error
):
    model = make_model(env_id, action_mode, reward_mode, fault_at=FAULT_AT, error=error)
    with pytest.raises(type(error)):
        model.learn(TOTAL)
    assert model.num_timesteps == FAULT_AT - 1, "the failed step was counted"
    assert_map_consistent(model)
    assert_usable(model, tmp_path)
    model.learn(TOTAL - model.num_timesteps, reset_num_timesteps=False)
    assert model.num_timesteps == TOTAL
    assert_same(state_of(model), straight[f"{action_mode}-{reward_mode}"])


@pytest.mark.parametrize(("action_mode", "reward_mode", "env_id"), VARIANTS, ids=IDS)
@pytest.mark.parametrize("at_step", [FAULT_AT, 250], ids=["mid-episode", "episode-end"])
def test_callback_exception_propagates_and_learning_continues_exactly(
    tmp_path, straight, action_mode, reward_mode, env_id, at_step
):
    model = make_model(env_id, action_mode, reward_mode)
    with pytest.raises(CallbackFault, match="user callback"):
        model.learn(TOTAL, callback=RaiseAt(at_step, CallbackFault("user callback failed")))
    # the step the callback saw was learned: the callback runs after the update
    assert model.num_timesteps == at_step
    assert_map_consistent(model)
    assert_usable(model, tmp_path)
    model.learn(TOTAL - model.num_timesteps, reset_num_timesteps=False)
    assert_same(state_of(model), straight[f"{action_mode}-{reward_mode}"])


class NaNAt(gym.Wrapper):
    """Return an observation with a NaN at the given step (a broken sensor)."""

    def __init__(self, env: gym.Env, at_step: int) -> None:
        super().__init__(env)
        self.at_step, self.steps = at_step, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        if self.steps == self.at_step:
            obs = obs.copy()
            obs[3] = np.nan
        return obs, reward, terminated, truncated, info


def test_bad_observation_from_env_is_refused_and_the_map_stays_clean(tmp_path):
    env = NaNAt(gym.make("WallFollowing-v1"), at_step=100)
    model = ContinuousActionQ("ITPMPolicy", env, seed=3)
    with pytest.raises(ValueError, match=r"NaN|finite"):
        model.learn(TOTAL)
    assert_map_consistent(model)  # the NaN never reached the map
    assert_usable(model, tmp_path)
    model.learn(50, reset_num_timesteps=False)
    assert_map_consistent(model)
