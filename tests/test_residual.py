"""Residual SAC's wrapper (sb3_cq.ResidualReflexWrapper): a correction added to the reflex's action."""

from __future__ import annotations

import numpy as np
import pytest

# ------------------------------------------------------------------------------------------------
# residual SAC's wrapper: a correction added to the reflex's action
# ------------------------------------------------------------------------------------------------


def _room(**kwargs):
    import gymnasium as gym
    import wallfollow  # noqa: F401

    return gym.make("WallFollowing-v1", **kwargs)


@pytest.mark.parametrize("reflex", ["paper", "safe"])
def test_residual_wrapper_zero_correction_is_the_reflex(reflex):
    """A zero correction drives the robot exactly as the reflex alone does: same observations, rewards,
    terminations and infos, step for step, over two episodes (failures and recoveries included)."""
    from sb3_cq import ResidualReflexWrapper

    plain = _room(reflex=reflex)
    wrapped = ResidualReflexWrapper(_room(reflex=reflex), plain.unwrapped.reflex)
    failures = 0
    for seed in (3, 4):
        o1, _ = plain.reset(seed=seed)
        o2, _ = wrapped.reset(seed=seed)
        done = False
        while not done:
            np.testing.assert_array_equal(wrapped.action(np.zeros(1)), plain.unwrapped.reflex(o1))
            o1, r1, te1, tr1, i1 = plain.step(plain.unwrapped.reflex(o1))
            o2, r2, te2, tr2, i2 = wrapped.step(np.zeros(1, np.float32))
            np.testing.assert_array_equal(o1, o2)
            assert (r1, te1, tr1) == (r2, te2, tr2)
            assert {k: i1[k] for k in ("failures", "collisions", "steer_total_deg")} == {
                k: i2[k] for k in ("failures", "collisions", "steer_total_deg")
            }
            np.testing.assert_array_equal(i1["pose"], i2["pose"])
            done = te1 or tr1
        failures += i1["failures"]
    if reflex == "paper":
        assert failures > 0  # the recovery after a failure was exercised too


def test_residual_wrapper_action_formula_and_bounds():
    import gymnasium as gym

    from sb3_cq import ResidualReflexWrapper
    from sb3_cq.wrappers.residual import DEFAULT_SCALE

    class Inner(gym.Env):
        observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        action_space = gym.spaces.Box(np.array([-2.0, 0.0], np.float32), np.array([2.0, 1.0], np.float32))

        def reset(self, seed=None, options=None):
            return np.zeros(1, np.float32), {}

        def step(self, action):
            self.executed = action
            return np.zeros(1, np.float32), 0.0, False, False, {}

    env = ResidualReflexWrapper(Inner(), lambda obs: [1.5, 0.5])
    assert DEFAULT_SCALE == 0.5 and env.scale == 0.5
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    env.reset()
    # half ranges 2 and 0.5: a correction of (0.5, -1) moves the action by (0.5 * 2 * 0.5, -0.5 * 0.5)
    env.step(np.array([0.5, -1.0]))
    np.testing.assert_allclose(env.unwrapped.executed, [2.0, 0.25])
    env.step(np.array([1.0, 1.0]))  # 1.5 + 1 and 0.5 + 0.25, clipped to the bounds
    np.testing.assert_allclose(env.unwrapped.executed, [2.0, 0.75])
    assert env.unwrapped.executed.dtype == np.float32
    wide = ResidualReflexWrapper(Inner(), lambda obs: [-2.0, 0.0], scale=1.0)
    wide.reset()
    wide.step(np.array([1.0, 1.0]))
    np.testing.assert_allclose(wide.unwrapped.executed, [0.0, 0.5])
    with pytest.raises(ValueError, match="scale"):
        ResidualReflexWrapper(Inner(), lambda obs: [0.0, 0.0], scale=0)
    with pytest.raises(TypeError, match="Box"):
        ResidualReflexWrapper(_room(continuous=False), lambda obs: 0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0]))
