"""Bad input to ContinuousActionQ gets a clear error naming the problem (issue 6)."""

import gymnasium as gym
import numpy as np
import pytest
from corridor import CorridorEnv, CorridorReflex, make_corridor
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit

from sb3_cq import ContinuousActionQ

MADE = []


def _marker_env():
    MADE.append(1)
    return CorridorEnv()


gym.register("SB3CQValidationMarker-v0", entry_point=_marker_env, max_episode_steps=50)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"receptive_field": 0.0}, ValueError, r"receptive_field \(k_r\) must be > 0"),
        ({"receptive_field": -0.1}, ValueError, "receptive_field"),
        ({"initial_q": float("nan")}, ValueError, "initial_q must be finite"),
        ({"initial_q": float("inf")}, ValueError, "initial_q must be finite"),
        ({"initial_q": -1.0}, ValueError, r"initial_q \(k_q\) must be > 0"),
        ({"learning_rate": 0.0}, ValueError, r"learning_rate \(α\) must be in \(0, 1\]"),
        ({"learning_rate": 1.5}, ValueError, "learning_rate"),
        ({"learning_rate": lambda p: 2.0}, ValueError, "schedule's value"),
        ({"nearest_lr": -0.01}, ValueError, r"nearest_lr \(δ\) must be in \[0, 1\]"),
        ({"neighbor_lr": 1.01}, ValueError, r"neighbor_lr \(δ_r\)"),
        ({"average_reward_lr": -0.1}, ValueError, r"average_reward_lr \(β0\)"),
        ({"gamma": 1.0}, ValueError, r"gamma \(γ\) must be in \[0, 1\)"),
        ({"gamma": -0.01}, ValueError, "gamma"),
        ({"trace_decay": 1.2}, ValueError, r"trace_decay \(λ\) must be in \[0, 1\]"),
        ({"exploration_rate": -0.5}, ValueError, r"exploration_rate \(ε\)"),
        ({"n_actions": 1, "action_mode": "discrete"}, ValueError, "n_actions .M. must be at least 2"),
        ({"n_actions": 2}, ValueError, "continuous' needs n_actions >= 3"),
        ({"n_actions": 5.0}, TypeError, "n_actions .M. must be an integer"),
        ({"action_mode": "blend"}, ValueError, "unknown action_mode 'blend'"),
        ({"reward_mode": "total"}, ValueError, "unknown reward_mode 'total'"),
        ({"max_units": 0}, ValueError, "max_units must be None or a positive integer"),
        ({"reflex": 3}, TypeError, "reflex must be None"),
        ({"gamma": "0.9"}, TypeError, "gamma must be a real number"),
        ({"other_q_fraction": 1.0}, ValueError, r"other_q_fraction \(f\) must be in \[0, 1\)"),
        ({"other_q_fraction": -0.1}, ValueError, "other_q_fraction"),
        ({"observation_scale": "range"}, ValueError, "observation_scale must be None, 'bounds'"),
        ({"observation_scale": [1.0, 0.0]}, ValueError, "observation_scale must be > 0"),
        ({"observation_scale": ["a"]}, ValueError, "observation_scale must hold real numbers"),
    ],
)
def test_bad_hyperparameters_are_refused_before_any_work(kwargs, error, match):
    MADE.clear()
    with pytest.raises(error, match=match):
        ContinuousActionQ("ITPMPolicy", "SB3CQValidationMarker-v0", **kwargs)
    assert not MADE  # refused before the env was even built


def test_the_marker_env_id_does_build_the_env():
    MADE.clear()
    ContinuousActionQ("ITPMPolicy", "SB3CQValidationMarker-v0")
    assert MADE


class SpaceEnv(gym.Env):
    def __init__(self, observation_space, action_space, reflex=None):
        self.observation_space, self.action_space = observation_space, action_space
        if reflex is not None:
            self.reflex = reflex

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, False, {}


BOX16 = spaces.Box(0.0, 1.0, (16,), np.float32)
BOX1 = spaces.Box(-1.0, 1.0, (1,), np.float32)


@pytest.mark.parametrize(
    ("obs_space", "act_space", "mode", "match"),
    [
        (spaces.Discrete(4), BOX1, "continuous", "needs a Box observation space"),
        (spaces.Box(0, 1, (4, 4), np.float32), BOX1, "continuous", "1-D Box observation space"),
        (BOX16, spaces.MultiDiscrete([3, 3]), "discrete", "supports a Box of shape"),
        (BOX16, spaces.Dict({"a": BOX1}), "discrete", "supports a Box of shape"),
        (BOX16, spaces.Box(-1, 1, (2,), np.float32), "continuous", r"Box action space of shape \(1,\)"),
        (BOX16, spaces.Discrete(5), "continuous", "continuous' needs a Box action space"),
        (BOX16, spaces.Discrete(3), "discrete", "pass n_actions=3"),
    ],
)
def test_envs_that_do_not_fit_are_refused(obs_space, act_space, mode, match):
    env = SpaceEnv(obs_space, act_space, reflex=lambda obs: act_space.sample())
    with pytest.raises(ValueError, match=match):
        ContinuousActionQ("ITPMPolicy", env, action_mode=mode)


def test_missing_reflex_is_refused_unless_unbiased_initialisation_is_asked_for():
    with pytest.raises(ValueError, match=r"no `reflex` attribute.*reflex='none'"):
        ContinuousActionQ("ITPMPolicy", SpaceEnv(BOX16, BOX1))
    model = ContinuousActionQ("ITPMPolicy", SpaceEnv(BOX16, BOX1), reflex="none", seed=0).learn(50)
    assert model.policy.learner.reflex_index is None and model.policy.itpm.n_units > 0
    action, _ = model.predict(np.zeros(16, dtype=np.float32))
    assert action.shape == (1,)


@pytest.mark.parametrize(
    ("reflex", "match"),
    [
        (lambda obs: np.array([2.0], dtype=np.float32), r"outside the action space \[-1.0, 1.0\]"),
        (lambda obs: np.array([np.nan], dtype=np.float32), "outside the action space"),
        (lambda obs: np.zeros(2, dtype=np.float32), r"expected one action of shape \(1,\)"),
        (lambda obs: "left", "expected one action"),
        (lambda obs: 1 / 0, "raised on the observation"),
    ],
)
def test_bad_reflex_is_refused(reflex, match):
    with pytest.raises(ValueError, match=match):
        ContinuousActionQ("ITPMPolicy", make_corridor(), reflex=reflex)


def test_discrete_reflex_outside_the_space_is_refused():
    with pytest.raises(ValueError, match="outside the action space Discrete"):
        ContinuousActionQ(
            "ITPMPolicy", make_corridor(discrete=True), action_mode="discrete", reflex=lambda o: 7
        )


def test_reflex_failing_during_learning_names_the_reflex():
    calls = []

    def flaky(obs):
        calls.append(1)
        if len(calls) > 1:
            raise RuntimeError("sensor fault")
        return np.zeros(1, dtype=np.float32)

    model = ContinuousActionQ("ITPMPolicy", make_corridor(), reflex=flaky)
    with pytest.raises(ValueError, match=r"the reflex .* raised.*sensor fault"):
        model.learn(10)


@pytest.mark.parametrize(
    ("obs", "match"),
    [
        (np.full(16, np.nan, dtype=np.float32), "NaN or inf"),
        (np.r_[np.zeros(15), np.inf].astype(np.float32), r"NaN or inf \(first at index \[15\]\)"),
        (np.zeros(15, dtype=np.float32), r"Unexpected observation shape \(15,\)"),
        (np.zeros((2, 3, 16), dtype=np.float32), "Unexpected observation shape"),
        (np.array(["a"] * 16), "must be numeric"),
        ((np.zeros(16, dtype=np.float32), {}), "You have passed a tuple"),
    ],
)
def test_bad_observations_in_predict(obs, match):
    model = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=0)
    with pytest.raises(ValueError, match=match):
        model.predict(obs)


class BadObsEnv(CorridorEnv):
    def __init__(self, bad, at_step):
        super().__init__()
        self.bad, self.at_step, self.t = bad, at_step, 0

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed)
        return (self.bad if self.at_step == 0 else obs), info

    def step(self, action):
        obs, *rest = super().step(action)
        self.t += 1
        return (self.bad if self.t == self.at_step else obs), *rest


@pytest.mark.parametrize(
    ("bad", "at_step", "match"),
    [
        (np.full(16, np.nan, dtype=np.float32), 3, "step observation contains NaN or inf"),
        (np.zeros(16, dtype=np.float32) + np.inf, 0, "reset observation contains NaN or inf"),
    ],
)
def test_bad_observations_in_learn(bad, at_step, match):
    model = ContinuousActionQ("ITPMPolicy", TimeLimit(BadObsEnv(bad, at_step), 50), reflex=CorridorReflex())
    with pytest.raises(ValueError, match=match):
        model.learn(20)
    if at_step:
        assert np.isfinite(model.policy.itpm.q_values).all()  # the model stays consistent
        model.predict(np.zeros(16, dtype=np.float32))


def test_exploration_rate_in_continuous_mode_warns_that_it_is_ignored():
    with pytest.warns(UserWarning, match=r"exploration_rate=0.3 is ignored in action_mode='continuous'"):
        model = ContinuousActionQ("ITPMPolicy", make_corridor(), exploration_rate=0.3)
    assert model.exploration_rate == 0.3


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"initial_q": 1e200}, r"initial_q \(k_q\) must be at most 1e\+06"),
        ({"initial_q": 1e6 + 1}, r"initial_q \(k_q\) must be at most 1e\+06"),
        ({"n_actions": 10**7}, r"n_actions \(M\) must be at least 2 and at most 1024"),
        ({"n_actions": 1025}, r"n_actions \(M\) must be at least 2 and at most 1024"),
    ],
)
def test_values_whose_arithmetic_or_memory_would_blow_up_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ContinuousActionQ("ITPMPolicy", CorridorEnv(), **kwargs)


def test_the_largest_allowed_initial_q_learns_without_overflow():
    model = ContinuousActionQ("ITPMPolicy", CorridorEnv(), initial_q=1e6, seed=0).learn(200)
    assert np.isfinite(model.policy.itpm.q_values).all()


def test_observation_dimension_past_the_limit_is_refused():
    env = SpaceEnv(gym.spaces.Box(0.0, 1.0, (5000,)), gym.spaces.Box(-1.0, 1.0, (1,)), reflex=lambda o: [0.0])
    with pytest.raises(ValueError, match=r"1 to 4096 observation dimensions"):
        ContinuousActionQ("ITPMPolicy", env)


@pytest.mark.parametrize("late", [50.0, -0.1, 0.0, float("nan"), float("inf")])
def test_a_schedule_that_goes_out_of_range_during_learn_is_refused_naming_the_progress(late):
    def schedule(progress_remaining):  # valid at the start, out of range in the second half
        return 0.1 if progress_remaining > 0.5 else late

    model = ContinuousActionQ("ITPMPolicy", CorridorEnv(), learning_rate=schedule, seed=0)
    with pytest.raises(
        ValueError, match=r"schedule's value at progress_remaining 0\.[0-9]+ is .*: expected a finite"
    ):
        model.learn(100)
    assert 40 <= model.num_timesteps <= 60
    assert np.isfinite(model.policy.itpm.q_values).all()  # the bad α never reached the map


def test_a_schedule_that_raises_during_learn_is_refused():
    def schedule(progress_remaining):
        if progress_remaining < 0.5:
            raise ZeroDivisionError("boom")
        return 0.1

    with pytest.raises(ValueError, match=r"schedule raised when called with 0\.[0-9]+: ZeroDivisionError"):
        ContinuousActionQ("ITPMPolicy", CorridorEnv(), learning_rate=schedule).learn(100)


def test_a_valid_schedule_learns_as_before():
    model = ContinuousActionQ("ITPMPolicy", CorridorEnv(), learning_rate=lambda p: 0.05 + 0.05 * p, seed=0)
    model.learn(100)
    assert model.policy.learner.learning_rate == pytest.approx(0.05 + 0.05 * 0.01)  # at the last step


@pytest.mark.parametrize("scale", [1e-300, 1e300, [1e-13] * 16])
def test_observation_scales_whose_squares_would_overflow_are_refused(scale):
    with pytest.raises(ValueError, match=r"observation_scale must lie in \[1e-12, 1e\+12\]"):
        ContinuousActionQ("ITPMPolicy", CorridorEnv(), observation_scale=scale)
