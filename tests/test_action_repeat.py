"""ActionRepeat: each decision is held for `repeat` environment steps; the residual form of Pendulum-v1
with a decision interval (`-conf residual_repeat`) starts exactly from the reflex."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from sb3_cq import ActionRepeat, ContinuousActionQ, ResidualReflexWrapper, reflex_for
from sb3_cq.zoo import hyperparameters, wrap_env


class _Counter(gym.Env):
    """Reward t at step t; terminates at step `end`, reports a failure at step `fail`."""

    observation_space = gym.spaces.Box(0.0, 100.0, shape=(1,))
    action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,))

    def __init__(self, end: int = 100, fail: int = -1) -> None:
        self.end, self.fail, self.t = end, fail, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action):
        self.t += 1
        obs = np.array([self.t], dtype=np.float32)
        return obs, float(self.t), self.t >= self.end, False, {"failure": self.t == self.fail}


@pytest.mark.parametrize("repeat", [1, 2, 4, 7])
def test_a_decision_is_the_inner_steps_of_the_same_action_with_their_summed_reward(repeat):
    wrapped, plain = ActionRepeat(gym.make("Pendulum-v1"), repeat=repeat), gym.make("Pendulum-v1")
    obs, _ = wrapped.reset(seed=3)
    plain.reset(seed=3)
    for action in (np.array([1.5], np.float32), np.array([-0.7], np.float32)):
        obs, reward, *_, info = wrapped.step(action)
        total = 0.0
        for _ in range(repeat):
            expected, r, *_ = plain.step(action)
            total += r
        np.testing.assert_array_equal(obs, expected)
        assert reward == pytest.approx(total, rel=1e-12)
        assert info["repeated_steps"] == repeat


@pytest.mark.parametrize(("end", "fail", "taken"), [(3, -1, 3), (100, 2, 2), (100, -1, 4)])
def test_the_repeat_stops_at_a_termination_or_a_failure(end, fail, taken):
    env = ActionRepeat(_Counter(end=end, fail=fail), repeat=4)
    env.reset(seed=0)
    obs, reward, terminated, _, info = env.step(np.zeros(1, np.float32))
    assert info["repeated_steps"] == taken and obs[0] == taken
    assert reward == sum(range(1, taken + 1))
    assert terminated == (end == taken)
    assert info["failure"] == (fail == taken)


def test_the_repeat_stops_at_the_time_limit():
    env = ActionRepeat(gym.make("Pendulum-v1", max_episode_steps=6), repeat=4)
    env.reset(seed=0)
    steps = []
    truncated = False
    while not truncated:
        *_, truncated, info = env.step(np.zeros(1, np.float32))
        steps.append(info["repeated_steps"])
    assert steps == [4, 2]


@pytest.mark.parametrize("repeat", [0, -1, 2.0, True, "4", None])
def test_a_bad_repeat_is_refused(repeat):
    with pytest.raises(ValueError, match="repeat must be an int >= 1"):
        ActionRepeat(gym.make("Pendulum-v1"), repeat=repeat)


def test_residual_repeat_starts_exactly_from_the_reflex(tmp_path):
    """The entry's wrappers in order (the reflex acts at every environment step, the correction is
    held), every unit favours the zero correction: before any TD update the executed actions are the
    reflex's; the model file keeps the reflex; learning counts decisions."""
    from sb3_cq.wrappers.residual import ZeroCorrection

    env = wrap_env(gym.make("Pendulum-v1"), "caq", "Pendulum-v1", conf="residual_repeat")
    assert isinstance(env, ActionRepeat) and env.repeat == 4
    assert isinstance(env.env, ResidualReflexWrapper)
    kwargs = hyperparameters("caq", "Pendulum-v1", conf="residual_repeat")
    model = ContinuousActionQ(env=env, seed=0, **{**kwargs, "other_q_fraction": 0.0})
    assert model.reflex == ZeroCorrection(1)
    reflex, plain = reflex_for("Pendulum-v1"), gym.make("Pendulum-v1")
    obs, _ = env.reset(seed=5)
    expected, _ = plain.reset(seed=5)
    for _ in range(30):
        correction, _ = model.predict(obs, deterministic=True)
        assert correction[0] == 0.0
        obs, *_ = env.step(correction)
        for _ in range(4):  # the reflex, acting on every environment step's observation
            expected, *_ = plain.step(reflex(expected))
        np.testing.assert_array_equal(obs, expected)
    model.learn(200)
    assert model.num_timesteps == 200
    model.save(tmp_path / "m.zip")
    assert ContinuousActionQ.load(tmp_path / "m.zip").reflex == ZeroCorrection(1)


def test_the_action_gap_benchmark_writes_its_table(tmp_path):
    """benchmarks.scripts.action_gap (the evidence in sb3_cq.wrappers.action_repeat's docstring): without a
    correction the return is the reflex's whatever k; a correction changes it; the script writes one row per
    (γ, k)."""
    from benchmarks.scripts.action_gap import GAMMAS, discounted_return, main, swing_states

    state, torque = swing_states(1)[0]
    assert abs(torque) in (0.0, 1.0)  # the reflex pumps with ±1 N·m or coasts
    assert discounted_return(state, 0.0, 1, 0.95) == discounted_return(state, 0.0, 4, 0.95)
    assert discounted_return(state, 1.0, 4, 0.95) != discounted_return(state, 0.0, 4, 0.95)
    out = tmp_path / "gap.md"
    assert main(["--episodes", "1", "--out", str(out)]) == 0
    rows = [line for line in out.read_text().splitlines() if line.startswith("| 0.")]
    assert len(rows) == 2 * len(GAMMAS)
