"""The robot's recovery after a failure (paper, section 4: it "invokes the reflexes"), and the id versions."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from wallfollow import ENV_IDS, LEGACY_ENV_IDS, PaperReflex, WallFollowingEnv, WallFollowingReflex


def _first_failure(env: gym.Env, action, seed: int = 0, steps: int = 250):
    """Step with a constant action until a failure; returns the failure step's (obs, info)."""
    obs, info = env.reset(seed=seed)
    for _ in range(steps):
        obs, _, _, _, info = env.step(action)
        if info["failure"]:
            return obs, info
    raise AssertionError("no failure")


@pytest.mark.parametrize("continuous", [True, False])
def test_after_a_failure_the_reflex_acts_whatever_the_agent_sends(continuous):
    env = WallFollowingEnv(continuous=continuous, sensing="ideal")
    hard_left = np.array([-1.0], dtype=np.float32) if continuous else 0
    obs, _ = _first_failure(env, hard_left)
    reflex_steer = PaperReflex().index(obs) * 15.0 - 30.0  # [deg] of the reflex's discrete action
    _, _, _, _, after = env.step(hard_left)
    assert after["recovery"] is True
    assert after["steer_deg"] == pytest.approx(reflex_steer)
    assert after["steer_deg"] != -30.0 or reflex_steer == -30.0


def test_recovery_executes_exactly_the_reflex_step():
    # two copies of the same env at the same failure: one sent junk, one sent the reflex's own action
    env_a = WallFollowingEnv(sensing="ideal")
    env_b = WallFollowingEnv(sensing="ideal")
    left = np.array([-1.0], dtype=np.float32)
    _first_failure(env_a, left, seed=3)
    _, info_b = _first_failure(env_b, left, seed=3)
    out_a = env_a.step(np.array([0.7], dtype=np.float32))
    out_b = env_b.step(info_b["reflex_action"])
    assert np.array_equal(out_a[0], out_b[0]) and out_a[1] == out_b[1]
    assert out_a[4]["pose"] == out_b[4]["pose"]


def test_no_recovery_when_switched_off_and_in_the_legacy_ids():
    env = WallFollowingEnv(sensing="ideal", reflex_recovery=False)
    left = np.array([-1.0], dtype=np.float32)
    _first_failure(env, left)
    _, _, _, _, after = env.step(left)
    assert after["recovery"] is False and after["steer_deg"] == -30.0


def test_recovery_is_only_the_step_after_a_failure_and_reset_clears_it():
    env = WallFollowingEnv(sensing="ideal")
    left = np.array([-1.0], dtype=np.float32)
    env.reset(seed=0)
    previous_failure = False
    for _ in range(250):
        _, _, _, _, info = env.step(left)
        assert info["recovery"] is previous_failure
        previous_failure = info["failure"]
        if previous_failure:
            break
    _, info = env.reset(seed=1)
    assert info["recovery"] is False
    _, _, _, _, info = env.step(left)
    assert info["recovery"] is False


def test_the_agents_action_is_still_checked_during_recovery():
    env = WallFollowingEnv(sensing="ideal")
    _first_failure(env, np.array([-1.0], dtype=np.float32))
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        env.step(np.array([3.0], dtype=np.float32))


def test_id_versions():
    assert set(ENV_IDS) == {
        "WallFollowing-v1", "WallFollowingDiscrete-v1", "WallFollowingFurnished-v1",
        "WallFollowingFurnishedDiscrete-v1",
    }  # fmt: skip
    assert {k.replace("-v0", "-v1") for k in LEGACY_ENV_IDS} == set(ENV_IDS)
    v1 = gym.make("WallFollowing-v1").unwrapped
    assert isinstance(v1.reflex, PaperReflex) and v1.reflex_recovery
    with pytest.warns(DeprecationWarning, match="out of date"):
        v0 = gym.make("WallFollowing-v0").unwrapped
    assert isinstance(v0.reflex, WallFollowingReflex) and not v0.reflex_recovery


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"reflex": "clever"}, "reflex must be one of \\['paper', 'safe'\\]"),
        ({"reflex_recovery": 1}, "True or False"),
    ],
)
def test_bad_reflex_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        WallFollowingEnv(**kwargs)
