"""``neighbor_smoothing`` ς (beyond the paper): Q read as a normalised Gaussian blend over the nearest unit
and its ITPM neighbours, δ credited in proportion to the weights. Hand-computed weights and updates on maps
of two and three units, the compiled step against the Python path, bad values, several robots, save ->
load."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import wallfollow  # noqa: F401
from stable_baselines3.common.env_util import make_vec_env
from table1 import learner_kwargs, map_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.td import TDLearner
from sb3_cq.map.itpm import ITPM, STEP_NEEDS_GENERAL_PATH, InsideStep
from sb3_cq.map.kernels import MAX_BLEND, Blend, Pair, new_blend
from sb3_cq.map.limits import MAX_DEGREE, InvalidMapStateError

ACTIONS = [-1.0, 0.0, 1.0]


def _two_units(**kwargs) -> TDLearner:
    # u0 at (0, 0) with Q = [0, 1, 0], u1 at (1, 0) with Q = [0, 0, 2], joined; units never move, k_r = 10
    learner = TDLearner(
        2,
        ACTIONS,
        reflex_index=lambda x: 1,
        seed=0,
        **learner_kwargs(receptive_field=10.0, nearest_lr=0.0, neighbor_lr=0.0, gamma=0.5),
        **kwargs,
    )
    zeros = np.zeros(3)
    learner.itpm.add_unit(np.array([0.0, 0.0]), np.array([0.0, 1.0, 0.0]), zeros)
    learner.itpm.add_unit(np.array([1.0, 0.0]), np.array([0.0, 0.0, 2.0]), zeros)
    learner.itpm.add_edge(0, 1)
    return learner


def test_weights_on_three_units_by_hand():
    # w0 = (0, 0), w1 = (1, 0), w2 = (0, 2), edges 0-1 and 0-2; x = (0.2, 0) is nearest to u0, whose
    # nearest neighbour is u1 at 1: σ = ς · 1 = 0.5, 2σ² = 0.5; ‖x − w‖² = 0.04, 0.64, 4.04:
    # g = exp(−0.04/0.5), exp(−0.64/0.5), exp(−4.04/0.5), normalised
    itpm = ITPM(2, 3, **map_kwargs())
    for position in ((0.0, 0.0), (1.0, 0.0), (0.0, 2.0)):
        itpm.add_unit(np.array(position), np.zeros(3), np.zeros(3))
    itpm.add_edge(0, 1)
    itpm.add_edge(0, 2)
    blend = tuple(new_blend(3))
    itpm.neighborhood(0, np.array([0.2, 0.0]), 0.5, blend)
    b = Blend(*blend)
    assert b.size[0] == 3 and b.units[:3].tolist() == [0, 1, 2]
    assert b.weights[:3].tolist() == pytest.approx(
        [0.7683267001602172, 0.23141555494585944, 0.0002577448939234117]
    )
    # u1's only neighbour is u0: the winner u1 and u0
    itpm.neighborhood(1, np.array([0.9, 0.0]), 0.5, blend)
    assert b.size[0] == 2 and b.units[:2].tolist() == [1, 0]
    assert b.weights[1] == pytest.approx(1.0 / (1.0 + math.exp((0.81 - 0.01) / 0.5)))
    # ς = 0, or a unit without neighbours: the winner alone, weight 1 (the paper)
    itpm.neighborhood(0, np.array([0.2, 0.0]), 0.0, blend)
    assert b.size[0] == 1 and b.weights[0] == 1.0
    lone = ITPM(2, 3, **map_kwargs())
    lone.add_unit(np.zeros(2), np.zeros(3), np.zeros(3))
    lone.neighborhood(0, np.array([0.1, 0.0]), 1.0, blend)
    assert b.size[0] == 1 and b.units[0] == 0 and b.weights[0] == 1.0
    assert MAX_BLEND == MAX_DEGREE + 1  # a blend holds a unit and as many neighbours as a unit may have


@pytest.mark.parametrize(
    ("reward_mode", "delta", "dq0", "dq1"),
    [  # discounted: target z + γ Q̃(x', a'), γ = 0.5; average: z − ρ + Q̃(x', a'), ρ = 0 at the first step
        ("discounted", 0.6865295026573944, 0.038595075355880124, 0.03005787490985932),
        ("average", 1.2487060035431927, 0.0701993171707001, 0.05467128318361916),
    ],
)
def test_one_discrete_step_by_hand(reward_mode, delta, dq0, dq1):
    # ς = 1: σ = 1 (the units are 1 apart), 2σ² = 2. At x = (0.25, 0): b' = u0, g1/g0 = exp(−(0.5625 −
    # 0.0625)/2) = exp(−0.25): w0 = 0.5621765008857981, w1 = 0.4378234991142019; Q̃(x, ·) = w0 [0, 1, 0] + w1
    # [0, 0, 2] = [0, 0.56218, 0.87565]: a = 2. At x' = (0.75, 0): b' = u1, the same weights swapped:
    # Q̃(x', ·) = [0, 0.43782, 1.12435], a' = 2. δ = target − Q̃(x, 2) = target − 0.8756469982284038;
    # e(0, 2) = w0, e(1, 2) = w1 (each unit's share of Q̃(x, a)): ΔQ(j, 2) = α δ w_j, α = 0.1
    learner = _two_units(action_mode="discrete", reward_mode=reward_mode, neighbor_smoothing=1.0)
    learner.start(np.array([0.25, 0.0]))
    assert learner.pair == Pair(0, 2, 0.0, 0.0)
    assert learner.robot.blend_units() == [0, 1]
    got = learner.step(1.0, np.array([0.75, 0.0]))
    assert got == pytest.approx(delta)
    q = learner.itpm.q_values
    assert q[0].tolist() == pytest.approx([0.0, 1.0, dq0])
    assert q[1].tolist() == pytest.approx([0.0, 0.0, 2.0 + dq1])
    assert learner.itpm.traces[:, 2].tolist() == pytest.approx([0.5621765008857981, 0.4378234991142019])
    assert learner.pair.unit == 1 and learner.robot.blend_units() == [1, 0]


def test_continuous_traces_are_each_units_share_of_the_blend():
    # continuous mode: l = 2 (the last action, no right weight), left = 1 / (2 + (Q̃(x,2) − Q̃(x,1))²) read
    # from Q̃; e(j, ϱ) = w_j times the paper's trace shares 1 / (1 + left) and left / (1 + left)
    learner = _two_units(neighbor_smoothing=1.0)
    learner.start(np.array([0.25, 0.0]))
    w0, w1 = 0.5621765008857981, 0.4378234991142019
    row = np.array([0.0, w0, 2.0 * w1])  # Q̃(x, ·)
    left = 1.0 / (2.0 + (row[2] - row[1]) ** 2)
    assert learner.pair.best == 2 and learner.pair.left == pytest.approx(left) and learner.pair.right == 0.0
    assert learner.action_value == pytest.approx(1.0 - left)  # a = a_2 + left (a_1 − a_2)
    learner.step(0.0, np.array([0.75, 0.0]))
    share = np.array([0.0, left, 1.0]) / (1.0 + left)
    np.testing.assert_allclose(learner.itpm.traces, np.outer([w0, w1], share), rtol=1e-12)


def test_predict_reads_the_blend_too():
    learner = _two_units(action_mode="discrete", neighbor_smoothing=1.0)
    paper = _two_units(action_mode="discrete")
    x = np.array([[0.25, 0.0]])
    assert learner.greedy_actions(x)[1].tolist() == [2]  # Q̃(x, ·) = [0, 0.56, 0.88]
    assert paper.greedy_actions(x)[1].tolist() == [1]  # u0 alone: Q = [0, 1, 0]
    assert learner.itpm.q_values.tolist() == paper.itpm.q_values.tolist()  # predicting changed nothing


def _run(learner: TDLearner, xs: np.ndarray) -> list[float]:
    learner.start(xs[0])
    deltas = []
    for k, x in enumerate(xs[1:]):
        deltas.append(learner.step(float(k % 3) - 1.0, x, failure=k % 97 == 96))
        if k % 50 == 49:
            learner.end_episode()
            learner.start(x)
    return deltas


@pytest.mark.parametrize("action_mode", ["continuous", "discrete"])
def test_the_compiled_step_is_the_python_path_bit_for_bit(monkeypatch, action_mode):
    xs = np.random.default_rng(3).uniform(0.0, 1.0, size=(400, 2))

    def learner() -> TDLearner:
        kwargs = learner_kwargs(receptive_field=0.15)
        return TDLearner(
            2, ACTIONS, action_mode, reflex_index=lambda x: 1, seed=0, neighbor_smoothing=0.7, **kwargs
        )

    fast = learner()
    fast_deltas = _run(fast, xs)
    slow = learner()
    # every step through the general path (as if x' always needed it): steps 3-8 one by one in Python
    monkeypatch.setattr(
        slow.itpm,
        "step_inside",
        lambda *args: InsideStep(STEP_NEEDS_GENERAL_PATH, Pair(0, 0, 0.0, 0.0), 0.0, 0.0),
    )
    slow_deltas = _run(slow, xs)
    assert fast_deltas == slow_deltas
    for name in ("q_values", "traces", "positions"):
        assert np.array_equal(getattr(fast.itpm, name), getattr(slow.itpm, name))
    assert fast.itpm.edges == slow.itpm.edges and fast.itpm.n_units > 10


def test_off_is_the_paper():
    def run(**kwargs) -> ContinuousActionQ:
        return ContinuousActionQ("ITPMPolicy", gym.make("WallFollowing-v1"), seed=0, **kwargs).learn(600)

    a, b = run(), run(neighbor_smoothing=0.0)
    for name in ("q_values", "traces", "positions"):
        assert np.array_equal(getattr(a.policy.itpm, name), getattr(b.policy.itpm, name))
    assert a.policy.learner.robot.blend is None and "blend_units" not in a.policy.learner.get_state()
    c = run(neighbor_smoothing=0.5)
    assert not np.array_equal(a.policy.itpm.q_values[:10], c.policy.itpm.q_values[:10])


@pytest.mark.parametrize(
    ("value", "error", "words"),
    [
        (-0.5, ValueError, r"neighbor_smoothing \(ς\) must be in \[0, 10\]"),
        (10.5, ValueError, r"neighbor_smoothing \(ς\) must be in \[0, 10\]"),
        (float("nan"), ValueError, "neighbor_smoothing must be finite"),
        ("wide", TypeError, "neighbor_smoothing must be a real number"),
        (True, TypeError, "neighbor_smoothing must be a real number"),
    ],
)
def test_bad_values_are_refused(value, error, words):
    with pytest.raises(error, match=words):
        ContinuousActionQ("ITPMPolicy", "MountainCarContinuous-v0", neighbor_smoothing=value)


def test_a_bad_saved_blend_is_refused():
    learner = _two_units(neighbor_smoothing=1.0)
    learner.start(np.array([0.25, 0.0]))
    state = learner.get_state()
    assert state["blend_units"].tolist() == [0, 1] and state["blend_weights"].sum() == pytest.approx(1.0)
    for change in (
        {"blend_units": np.array([1, 0])},  # not the pair's unit first
        {"blend_units": np.array([0, 7])},  # no such unit
        {"blend_weights": np.array([0.9, 0.3])},  # not normalised
        {"blend_weights": np.array([0.5, 0.5], dtype=np.float32)},
    ):
        with pytest.raises(InvalidMapStateError, match="blend"):
            learner.set_state({**state, **change})
    missing = {k: v for k, v in state.items() if k != "blend_weights"}
    with pytest.raises(InvalidMapStateError, match="missing"):
        learner.set_state(missing)


def _model(n_envs: int) -> ContinuousActionQ:
    env = make_vec_env("WallFollowing-v1", n_envs=n_envs, seed=0)
    return ContinuousActionQ("ITPMPolicy", env, seed=0, neighbor_smoothing=0.5, other_q_fraction=0.1)


@pytest.mark.parametrize("n_envs", [1, 3])
def test_save_load_continue_is_not_saving(tmp_path, n_envs):
    straight = _model(n_envs).learn(1200)
    half = _model(n_envs).learn(600)
    half.save(tmp_path / "m.zip")
    resumed = ContinuousActionQ.load(tmp_path / "m.zip", env=half.get_env(), force_reset=False)
    assert resumed.neighbor_smoothing == 0.5 and resumed.policy.learner.neighbor_smoothing == 0.5
    resumed.learn(600, reset_num_timesteps=False)
    for name in ("q_values", "traces", "positions"):
        assert np.array_equal(getattr(straight.policy.itpm, name), getattr(resumed.policy.itpm, name))
    robots = resumed.policy.learner.robots
    assert len(robots) == n_envs and all(robot.blend_units()[0] == robot.pair.unit for robot in robots)
    if n_envs > 1:  # each robot reads its own blend
        assert len({tuple(robot.blend_units()) for robot in robots}) > 1


def test_smoothing_and_the_exploration_bonus_are_not_combined():
    with pytest.raises(ValueError, match="neighbor_smoothing and exploration_bonus cannot be combined"):
        ContinuousActionQ("ITPMPolicy", "Pendulum-v1", neighbor_smoothing=0.5, exploration_bonus=0.5)


def test_smoothing_and_replay_are_not_combined():
    # a replay updates the nearest unit's Q alone, not the blend the smoothed learner reads
    with pytest.raises(
        ValueError, match="neighbor_smoothing and replay_size/replay_updates cannot be combined"
    ):
        ContinuousActionQ(
            "ITPMPolicy", "Pendulum-v1", neighbor_smoothing=0.5, replay_size=100, replay_updates=1
        )
