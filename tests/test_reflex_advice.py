"""The reflex advice (``reflex_advice`` ω, beyond the paper; look-ahead advice, Wiewiora et al. 2003): the
selection on Q(i, ϱ) + Φ(x, ϱ) and the shaped TD error against hand computations in every variant,
``predict`` selecting as learning does, the advice of each robot saved with the state and the model file,
ω = 0 leaving the paper's learner as it is, and bad values and combinations refused by name."""

from __future__ import annotations

import math

import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from model_files import resumed_with_two_envs
from reflex_helpers import one_unit_model, random_walk
from table1 import learner_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.state import STATE_KEYS
from sb3_cq.learners.td import TDLearner
from sb3_cq.map.limits import InvalidMapStateError

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]


def _reflex(x: np.ndarray) -> int:
    # action 2 (straight) where x[0] < 0.5, else action 3
    return 2 if float(x[0]) < 0.5 else 3


def _learner(action_mode="discrete", reward_mode="discounted", **kwargs) -> TDLearner:
    # f = 0: a new unit's other Q-values are exactly 0; a receptive field that holds every x used below
    kwargs = {"other_q_fraction": 0.0, "receptive_field": 5.0, "initial_q": 3.0, **kwargs}
    return TDLearner(
        2, STEER, action_mode, reward_mode, reflex_index=_reflex, seed=0, **learner_kwargs(**kwargs)
    )


def _with_row(learner: TDLearner, row: list[float]) -> TDLearner:
    learner.start(np.array([0.2, 0.2]))  # unit 0 from the reflex (action 2)
    learner.itpm.q_values[0] = row
    return learner


@pytest.mark.parametrize(("omega", "best", "value", "advice"), [(1.0, 3, 3.5, 1.0), (0.4, 2, 3.0, 0.0)])
def test_discrete_selection_is_on_q_plus_the_advice_by_hand(omega, best, value, advice):
    # Q(0, ·) = [1, 2, 3, 2.5, 0]; at x = (0.8, 0.2) the reflex takes action 3: Q + Φ = [1, 2, 3, 2.5 + ω, 0]
    learner = _with_row(_learner(reflex_advice=omega), [1.0, 2.0, 3.0, 2.5, 0.0])
    chosen = learner._select_advised(0, np.array([0.8, 0.2]))
    assert (chosen.pair.best, chosen.greedy, chosen.q_value, chosen.advice) == (best, True, value, advice)


def test_the_continuous_blend_is_on_q_plus_the_advice_by_hand():
    # ω = 1, the reflex's action 3: Q + Φ = [1, 2, 3, 3.5, 0], l = 3; left = 1 / (2 + 0.5²) = 4/9, right =
    # 1 / (2 + 3.5²) = 4/57 (section 3.2 on Q + Φ); Q⁺(x, a) = (3.5 + 4/57 · 0 + 4/9 · 3) / (1 + 4/57 + 4/9),
    # Φ(x, a) = (1 + 0 + 0) / (1 + 4/57 + 4/9)
    learner = _with_row(_learner("continuous", reflex_advice=1.0), [1.0, 2.0, 3.0, 2.5, 0.0])
    chosen = learner._select_advised(0, np.array([0.8, 0.2]))
    norm = 1 + 4 / 57 + 4 / 9
    assert chosen.pair[:2] == (0, 3)
    assert chosen.pair.right == pytest.approx(4 / 57) and chosen.pair.left == pytest.approx(4 / 9)
    assert chosen.q_value == pytest.approx((3.5 + 4 / 9 * 3) / norm)
    assert chosen.advice == pytest.approx(1 / norm)
    # the executed action: a_3 + right (a_4 − a_3) + left (a_2 − a_3) = 15 + 15 · 4/57 − 15 · 4/9
    assert learner.action_value == 0.0  # start's pair (unit 0, the reflex's action 2, no blend weights)
    learner._commit(chosen.pair, True)
    assert learner.action_value == pytest.approx(15 + 15 * 4 / 57 - 15 * 4 / 9)


@pytest.mark.parametrize("reward_mode", ["discounted", "average"])
def test_the_td_error_is_shaped_by_the_advice_by_hand(reward_mode):
    # k_q = 3, the others 0, ω = 1, α = 0.1, γ = 0.95, z = 0.1. start at x0 = (0.2, 0.2): unit 0 from the
    # reflex's action 2, Φ(x0, 2) = ω. At x1 = (0.8, 0.2) the reflex takes action 3: Q + Φ = [0, 0, 3, 1, 0],
    # a' = 2 with Q⁺(x1, 2) = 3 and Φ(x1, 2) = 0.
    # discounted: δ = z + γ Q⁺(x1, a') − Φ(x0, a) − Q(0, 2) = 0.1 + 2.85 − 1 − 3 = −1.05 (no advice: −0.05)
    # average (ρ = 0): δ = z − ρ + Q⁺(x1, a') − Φ(x0, a) − Q(0, 2) = 0.1 + 3 − 1 − 3 = −0.9
    learner = _learner(reward_mode=reward_mode, reflex_advice=1.0, learning_rate=0.1, gamma=0.95)
    learner.start(np.array([0.2, 0.2]))
    assert learner.robot.advice == 1.0
    delta = learner.step(0.1, np.array([0.8, 0.2]))
    expected = -1.05 if reward_mode == "discounted" else -0.9
    assert delta == pytest.approx(expected)
    assert learner.itpm.q_values[0, 2] == pytest.approx(3.0 + 0.1 * expected)  # e(0, 2) = 1
    assert learner.pair.best == 2 and learner.robot.advice == 0.0  # Φ(x1, 2) = 0 for the next step
    # a terminal step: δ = z (− ρ) − Φ(x1, a) − Q(0, 2) (Φ of a terminal state is 0, no bootstrap); with
    # R-learning ρ = β0 δ = 0.1 · −0.9 after the greedy first step
    q, rho = float(learner.itpm.q_values[0, 2]), learner.rho
    assert rho == (0.0 if reward_mode == "discounted" else pytest.approx(-0.09))
    assert learner.step(0.1, np.array([0.8, 0.2]), terminated=True) == pytest.approx(0.1 - rho - 0.0 - q)


def test_an_advice_larger_than_the_gap_takes_the_reflexs_action_where_the_robot_is():
    # unit 0 was made where the reflex goes straight (action 2: Q 3, the others 0); at x = (0.8, 0.2), in its
    # receptive field, the reflex turns (action 3): ω = 4 > k_q makes the learner turn too, ω = 2 does not
    for omega, expected in ((4.0, 3), (2.0, 2)):
        learner = _learner(reflex_advice=omega)
        learner.start(np.array([0.2, 0.2]))
        learner.step(0.0, np.array([0.8, 0.2]))
        assert learner.pair == (0, expected, 0.0, 0.0)


def test_omega_0_is_the_papers_learner_and_state():
    runs = []
    for kwargs in ({}, {"reflex_advice": 0.0}):
        learner = _learner("continuous", receptive_field=0.2, **kwargs)
        runs.append(random_walk(learner, 4, 200)[0])
        assert set(learner.get_state()) == STATE_KEYS
    assert runs[0] == runs[1]


def _trained(action_mode: str, steps: int = 150) -> tuple[TDLearner, np.random.Generator]:
    learner = _learner(action_mode, "average", reflex_advice=1.5, receptive_field=0.2)
    return learner, random_walk(learner, 2, steps, failure_rate=0.05)[1]


@pytest.mark.parametrize("action_mode", ["continuous", "discrete"])
def test_a_state_round_trip_keeps_the_advice_and_continues_identically(action_mode):
    a, rng = _trained(action_mode)
    state = a.get_state()
    assert set(state) == STATE_KEYS | {"advice"}
    b = _learner(action_mode, "average", reflex_advice=1.5, receptive_field=0.2)
    b.set_state(state)
    assert b.robot.advice == a.robot.advice
    for _ in range(100):
        z, x = float(rng.choice([0.1, -3.0])), rng.random(2)
        assert a.step(z, x) == b.step(z, x)
    np.testing.assert_array_equal(b.itpm.q_values, a.itpm.q_values)


@pytest.mark.parametrize(
    "bad",
    [
        lambda v: v + 10.0,  # above ω
        lambda v: -v - 1.0,  # negative
        lambda v: v * np.nan,  # NaN
        lambda v: np.concatenate([v, v]),  # one entry per robot: too many
        lambda v: v.astype(np.float32),  # another dtype
    ],
)
def test_a_bad_advice_entry_is_refused_by_name(bad):
    a, _ = _trained("continuous", steps=30)
    state = a.get_state()
    state["advice"] = bad(state["advice"])
    with pytest.raises(InvalidMapStateError, match="entry 'advice'"):
        a.check_state(state)
    del state["advice"]
    with pytest.raises(InvalidMapStateError, match=r"missing \['advice'\]"):
        a.check_state(state)


@pytest.mark.parametrize("omega", [0.0, 5.0])
def test_predict_selects_on_q_plus_the_advice(omega):
    # the model's only unit is made where the reflex goes straight (action 2: Q 3, the others 0); once the
    # reflex turns there, predict turns with ω > k_q and goes straight with ω = 0 (the paper)
    model, reflex, obs = one_unit_model([0.0, 0.0, 3.0, 0.0, 0.0], reflex_advice=omega)
    assert int(model.predict(obs, deterministic=True)[0]) == 2
    reflex.turn = True
    assert int(model.predict(obs, deterministic=True)[0]) == (3 if omega else 2)


def test_a_model_with_advice_saves_loads_and_resumes_exactly_with_two_envs(tmp_path):
    _, half, resumed = resumed_with_two_envs(tmp_path, reflex_advice=1.5)
    assert resumed.reflex_advice == 1.5 and resumed.policy.learner.reflex_advice == 1.5
    advice = [robot.advice for robot in half.policy.learner.robots]
    assert [robot["advice"] for robot in resumed.loaded_robots] == advice


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"reflex_advice": -0.5}, r"reflex_advice \(ω\) must be in \[0, 1e6\].*got -0.5"),
        ({"reflex_advice": math.nan}, "reflex_advice must be finite"),
        ({"reflex_advice": math.inf}, "reflex_advice must be finite"),
        ({"reflex_advice": 2e6}, r"reflex_advice \(ω\) must be in \[0, 1e6\]"),
        ({"reflex_advice": "1"}, "reflex_advice must be a real number"),
        ({"reflex_advice": 1.0, "neighbor_smoothing": 0.5}, "reflex_advice and neighbor_smoothing cannot be"),
        ({"reflex_advice": 1.0, "exploration_bonus": 0.5}, "reflex_advice and exploration_bonus cannot be"),
        (
            {"reflex_advice": 1.0, "replay_size": 10, "replay_updates": 1},
            "reflex_advice and replay_size/replay_updates cannot be",
        ),
        ({"reflex_advice": 1.0, "reflex": "none"}, r"reflex_advice and reflex='none' cannot be combined"),
    ],
)
def test_bad_advice_and_combinations_are_refused(kwargs, words):
    with pytest.raises((TypeError, ValueError), match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", **kwargs)
