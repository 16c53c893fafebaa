"""``sb3_cq.TerminationFailure``: a terminating step reports ``info["failure"] = True``; a truncation, an
ordinary step and an env's own failure flag are left alone; ContinuousActionQ's yield acts at CartPole's
falls through it."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from sb3_cq import ContinuousActionQ, TerminationFailure


class _Scripted(gym.Env):
    """Steps return the (terminated, truncated, info) given, in order."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Discrete(2)

    def __init__(self, outcomes: list[tuple[bool, bool, dict[str, Any]]]) -> None:
        self.outcomes = list(outcomes)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        return np.zeros(1, np.float32), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        terminated, truncated, info = self.outcomes.pop(0)
        return np.zeros(1, np.float32), 1.0, terminated, truncated, dict(info)


@pytest.mark.parametrize(
    ("terminated", "truncated", "info", "failure"),
    [
        (True, False, {}, True),  # a termination: a failure
        (False, True, {}, None),  # a time limit: not a failure
        (False, False, {}, None),  # an ordinary step
        (True, True, {}, True),  # terminated and truncated at once: terminated decides
        (True, False, {"failure": False}, False),  # the env's own flag is kept
        (False, False, {"failure": True}, True),
    ],
)
def test_a_terminating_step_reports_a_failure_and_nothing_else_changes(terminated, truncated, info, failure):
    env = TerminationFailure(_Scripted([(terminated, truncated, {**info, "other": 7})]))
    env.reset(seed=0)
    _, reward, term, trunc, seen = env.step(0)
    assert (reward, term, trunc, seen.get("failure"), seen["other"]) == (
        1.0,
        terminated,
        truncated,
        failure,
        7,
    )


def test_on_cartpole_the_yield_acts_at_the_falls_only_through_the_wrapper():
    # R leads in every new unit (μ = 1): without failures R never yields, so every unit's R stays above its
    # best fixed action; with the wrapper each fall closes R's lead in the units with a trace on R
    def learnt(wrapped: bool) -> ContinuousActionQ:
        env = gym.make("CartPole-v1")
        env = TerminationFailure(env) if wrapped else env
        options = {"reflex_as_action": True, "reflex_action_lead": 1.0, "reflex_yields_at_failures": True}
        model = ContinuousActionQ("ITPMPolicy", env, action_mode="discrete", n_actions=2, seed=0, **options)
        return model.learn(3000)

    def leads(model: ContinuousActionQ) -> np.ndarray:
        q = model.policy.itpm.q_values
        return q[:, -1] - q[:, :-1].max(axis=1)

    assert (leads(learnt(False)) > 0.0).mean() > (leads(learnt(True)) > 0.0).mean()
    assert TerminationFailure(gym.make("CartPole-v1")).spec.id == "CartPole-v1"


class _Rewarded(_Scripted):
    """A scripted env whose steps also give the reward."""

    def __init__(self, outcomes: list[tuple[bool, float]]) -> None:
        super().__init__([(terminated, False, {}) for terminated, _ in outcomes])
        self.rewards = [reward for _, reward in outcomes]

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, _, terminated, truncated, info = super().step(action)
        return obs, self.rewards.pop(0), terminated, truncated, info


@pytest.mark.parametrize(
    ("terminated", "reward", "failure"),
    [
        (True, -100.0, True),  # LunarLander's crash
        (True, -50.0, None),  # at the threshold: not below it
        (True, 100.0, None),  # a landing: a success
        (False, -100.0, None),  # not a termination
    ],
)
def test_with_failure_below_only_a_termination_paying_less_is_a_failure(terminated, reward, failure):
    env = TerminationFailure(_Rewarded([(terminated, reward)]), failure_below=-50.0)
    env.reset(seed=0)
    assert env.step(0)[4].get("failure") is failure


@pytest.mark.parametrize(
    ("value", "error"), [("-50", TypeError), (True, TypeError), (float("nan"), ValueError)]
)
def test_a_bad_failure_below_is_refused(value, error):
    with pytest.raises(error, match="failure_below must be"):
        TerminationFailure(_Scripted([]), failure_below=value)


def test_gym_make_of_the_spec_rebuilds_it_with_its_threshold():
    env = TerminationFailure(gym.make("CartPole-v1"), failure_below=-5.0)
    again = gym.make(env.spec)
    assert isinstance(again, TerminationFailure) and again.failure_below == -5.0
