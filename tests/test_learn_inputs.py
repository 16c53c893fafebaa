"""learn() against hostile envs: every malformed reward, info['failure'] or observation gets a ValueError that
names what was wrong, before any Q-value changes (issue 21, items 2 and 5)."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_cq import ContinuousActionQ


class Hostile(gym.Env):
    """A 2-D env whose step ``bad_step`` returns the given reward, info['failure'] or observation."""

    metadata: ClassVar[dict] = {"render_modes": []}

    def __init__(self, bad_step: int = 5, reward: Any = 0.1, failure: Any = False, obs: Any = None) -> None:
        self.observation_space = spaces.Box(-1e300, 1e300, (2,), np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.bad_step, self.bad = bad_step, {"reward": reward, "failure": failure, "obs": obs}
        self.t = 0

    def reflex(self, obs: np.ndarray) -> np.ndarray:
        return np.array([0.0], dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(2), {}

    def step(self, action: np.ndarray) -> tuple[Any, Any, bool, bool, dict]:
        self.t += 1
        obs = np.array([0.1 * (self.t % 7), 0.0])
        if self.t != self.bad_step:
            return obs, 0.1, False, self.t >= 50, {"failure": False}
        bad = self.bad
        obs = obs if bad["obs"] is None else bad["obs"]
        return obs, bad["reward"], False, False, {"failure": bad["failure"]}


def _learn_until_the_bad_step(env: gym.Env | DummyVecEnv, match: str) -> None:
    model = ContinuousActionQ("ITPMPolicy", env, seed=0)
    model.learn(4)  # the map exists; the bad step is the next one
    q = model.policy.itpm.q_values.copy()
    with pytest.raises(ValueError, match=match) as caught:
        model.learn(20, reset_num_timesteps=False)
    np.testing.assert_array_equal(model.policy.itpm.q_values[: len(q)], q[: len(model.policy.itpm.q_values)])
    return caught.value


@pytest.mark.parametrize(
    ("reward", "words"),
    [
        (float("nan"), "is not finite in float32"),
        (float("inf"), "is not finite in float32"),
        (-float("inf"), "is not finite in float32"),
        (3.5e38, "is not finite in float32"),  # finite in float64, inf after DummyVecEnv's float32 cast
        (np.float32(1.0) * 0 + np.inf, "is not finite in float32"),
        ("0.1", "has dtype <U3"),  # SB3's Monitor reads it as 0.1; a reward is a number
        # SB3's Monitor (around every env learn() gets) reads a reward with float(): these fail there
        (10**400, "could not read as one number"),
        (None, "could not read as one number"),
        (1 + 2j, "could not read as one number"),
        (np.array([1.0, 2.0]), "could not read as one number"),
    ],
)
def test_a_malformed_reward_is_refused_before_any_q_value_changes(reward, words):
    error = _learn_until_the_bad_step(Hostile(bad_step=5, reward=reward), words)
    message = str(error)
    assert message.startswith("learn(), env step 5: env 0 returned")  # the step and the env
    assert "expected one real number" in message and len(message) < 600


@pytest.mark.parametrize("vec_env", ["dummy2", "wrapped"])
def test_a_non_finite_reward_is_refused_with_several_envs_and_any_vec_env(vec_env):
    from stable_baselines3.common.vec_env import VecMonitor

    if vec_env == "dummy2":
        # learn(4) is 2 steps of both envs: env 1's third step (env steps 5-6) is the bad one
        env = DummyVecEnv([lambda: Hostile(), lambda: Hostile(bad_step=3, reward=float("nan"))])
        match = r"env step 6: env 1 returned the reward np.float32\(nan\)"
    else:  # any VecEnv wrapper takes the generic path (VecEnv.step), checked the same way
        env = VecMonitor(DummyVecEnv([lambda: Hostile(bad_step=5, reward=float("inf"))]))
        match = r"env step 5: env 0 returned the reward np.float32\(inf\)"
    _learn_until_the_bad_step(env, match)


@pytest.mark.parametrize("failure", [np.array([1, 0]), "yes", 2, None])
def test_a_malformed_failure_flag_is_refused(failure):
    error = _learn_until_the_bad_step(Hostile(failure=failure), r"info\['failure'\] of env 0 at step 5")
    assert "expected True or False" in str(error)


@pytest.mark.parametrize("failure", [np.bool_(True), 1, 0, True])
def test_numpy_bools_and_0_1_are_failure_flags(failure):
    model = ContinuousActionQ("ITPMPolicy", Hostile(failure=failure), seed=0).learn(30)
    assert np.isfinite(model.policy.itpm.q_values).all()


@pytest.mark.parametrize(
    ("obs", "words"),
    [
        (np.array(["a", "b"]), "expected numbers of dtype float64"),
        (np.array([object(), 1.0], dtype=object), "expected numbers of dtype float64"),
        (np.array([1e200, 0.0]), r"beyond ±1e\+100"),  # finite, but its squared distances overflow
        (np.array([1.0000000000000002e100, 0.0]), r"beyond ±1e\+100"),  # squares finite, a unit unsaveable
        (np.array([np.nan, 0.0]), "contains NaN or inf"),
    ],
)
def test_a_malformed_observation_is_named(obs, words):
    _learn_until_the_bad_step(Hostile(obs=obs), words)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    reward=st.one_of(
        st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.none(), st.text(max_size=3)
    ),
    failure=st.one_of(st.booleans(), st.integers(-2, 3), st.none(), st.text(max_size=2)),
    obs=st.one_of(
        st.none(), st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=3)
    ),
)
def test_hostile_steps_raise_a_named_error_or_leave_a_finite_map(reward, failure, obs):
    # the sibling of test_model_file_fuzz for learn(): whatever one step returns, learn() either raises a
    # ValueError (a named check) or the map stays finite and saveable
    env = Hostile(bad_step=4, reward=reward, failure=failure, obs=None if obs is None else np.array(obs))
    model = ContinuousActionQ("ITPMPolicy", env, seed=0)
    try:
        model.learn(12)
    except ValueError as error:
        assert len(str(error)) < 1000 and ("env" in str(error) or "observation" in str(error))
        return
    itpm = model.policy.itpm
    assert np.isfinite(itpm.q_values).all() and np.isfinite(itpm.positions).all()
    learner = model.policy.learner
    learner.check_state(learner.get_state())  # save() would write it and load() read it
