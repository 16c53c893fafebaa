"""The reflex as an action (``reflex_as_action``, beyond the paper; sb3_cq/learners/reflex_column.py): a new
unit's row, the selection over the M fixed actions and the reflex's column R, the TD update of R, the action
sent to the env, ``predict`` selecting as learning does, the reflex's choice saved with the state and the
model file, False leaving the paper's learner as it is, and bad values and combinations refused by name."""

from __future__ import annotations

import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from gymnasium import spaces
from model_files import resumed_with_two_envs
from reflex_helpers import one_unit_model, random_walk
from table1 import learner_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.caq.stepping import action_reader
from sb3_cq.learners.reflex_column import reflex_column_row
from sb3_cq.learners.robot import Robot
from sb3_cq.learners.state import STATE_KEYS
from sb3_cq.learners.td import TDLearner
from sb3_cq.map.kernels import Pair
from sb3_cq.map.limits import InvalidMapStateError

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]
R = 5  # the reflex's column: M = 5


def _reflex(x: np.ndarray) -> int:
    # action 2 (straight) where x[0] < 0.5, else action 3
    return 2 if float(x[0]) < 0.5 else 3


def _learner(action_mode="discrete", reward_mode="discounted", **kwargs) -> TDLearner:
    # f = 0: a new unit's fixed actions are exactly 0; a receptive field that holds every x used below
    kwargs = {"other_q_fraction": 0.0, "receptive_field": 5.0, "initial_q": 3.0, **kwargs}
    return TDLearner(
        2,
        STEER,
        action_mode,
        reward_mode,
        reflex_index=_reflex,
        seed=0,
        reflex_as_action=True,
        **learner_kwargs(**kwargs),
    )


def _with_row(learner: TDLearner, row: list[float]) -> TDLearner:
    learner.start(np.array([0.2, 0.2]))  # unit 0 from the reflex
    learner.itpm.q_values[0] = row
    return learner


def test_a_new_units_row_by_hand():
    # k_q = 3, f = 0.5: the five fixed actions drawn in [0, 1.5] as the paper's (the same draws), the reflex's
    # action at the centre (2) at f k_q = 1.5, R at k_q = 3; the trace on R alone
    q_row, trace_row = reflex_column_row(5, 2, 3.0, 0.5, np.random.default_rng(7))
    draws = np.random.default_rng(7).uniform(0.0, 1.5, size=5)
    draws[2] = 1.5
    np.testing.assert_array_equal(q_row, [*draws, 3.0])
    np.testing.assert_array_equal(trace_row, [0, 0, 0, 0, 0, 1.0])


def test_a_new_units_row_with_a_lead_by_hand():
    # μ = 0.3: the paper's own row (the same five draws in [0, 1.5], the favoured action 2 at k_q = 3) and R
    # at k_q + μ = 3.3
    q_row, trace_row = reflex_column_row(5, 2, 3.0, 0.5, np.random.default_rng(7), lead=0.3)
    draws = np.random.default_rng(7).uniform(0.0, 1.5, size=5)
    draws[2] = 3.0
    np.testing.assert_array_equal(q_row, [*draws, 3.3])
    np.testing.assert_array_equal(trace_row, [0, 0, 0, 0, 0, 1.0])


@pytest.mark.parametrize("reward_mode", ["discounted", "average"])
def test_with_a_lead_a_unit_falls_back_on_the_papers_action_once_r_has_lost_it_by_hand(reward_mode):
    # k_q = 3, μ = 0.3, f = 0, α = 0.5, γ = 0.95: unit 0 at x0 = Q [0, 0, 3, 0, 0, 3.3] on R (Q 3.3 is the
    # value the first step bootstraps from). A failure at x1 makes unit 1 on R (Q 3.3):
    # discounted δ = −3 + 0.95 · 3.3 − 3.3 = −3.165; average δ = −3 + 3.3 − 3.3 = −3 (ρ = 0).
    # Q(0, R) = 3.3 + 0.5 δ < 3: back at x0, unit 0 now selects the paper's action 2 (Q 3)
    learner = _learner(reward_mode=reward_mode, learning_rate=0.5, gamma=0.95, reflex_action_lead=0.3)
    learner.start(np.array([0.2, 0.2]))
    np.testing.assert_array_equal(learner.itpm.q_values[0], [0, 0, 3.0, 0, 0, 3.3])
    delta = learner.step(-3.0, np.array([0.25, 0.2]), failure=True)
    expected = -3.0 + 0.95 * 3.3 - 3.3 if reward_mode == "discounted" else -3.0
    assert delta == pytest.approx(expected)
    assert learner.pair == (1, R, 0.0, 0.0)
    # e(1, R) = 1 is set before step 6, so the new unit's Q learns from this δ too (the paper's order)
    assert learner.itpm.q_values[1, R] == pytest.approx(3.3 + 0.5 * expected)
    assert learner.itpm.q_values[0, R] == pytest.approx(3.3 + 0.5 * expected)
    learner.end_episode()
    learner.start(np.array([0.2, 0.2]))
    assert learner.pair == (0, 2, 0.0, 0.0) and learner.robot.reflex_choice == -1


def test_without_the_lead_at_failures_a_unit_made_at_a_failure_starts_as_the_papers_by_hand():
    # μ = 0.3, reflex_lead_at_failures=False, k_q = 3, f = 0, α = 0.5, γ = 0.95: unit 0 (no failure) on R,
    # Q [0, 0, 3, 0, 0, 3.3]; the failure at x1 = (0.8, 0.2) makes unit 1 with the paper's row and R below it,
    # Q [0, 0, 0, 3, 0, 2.7] (the reflex turns there: action 3), on the pair (1, 3) with e(1, 3) = 1:
    # δ = −3 + 0.95 · 3 − 3.3 = −3.45; ΔQ = α δ on Q(0, R) and Q(1, 3) (both traces 1), Q(1, R) untouched
    learner = _learner(learning_rate=0.5, gamma=0.95, reflex_action_lead=0.3, reflex_lead_at_failures=False)
    learner.start(np.array([0.2, 0.2]))
    assert learner.pair == (0, R, 0.0, 0.0)
    delta = learner.step(-3.0, np.array([0.8, 0.2]), failure=True)
    assert delta == pytest.approx(-3.45)
    assert learner.pair == (1, 3, 0.0, 0.0) and learner.robot.reflex_choice == -1
    np.testing.assert_allclose(learner.itpm.q_values[0], [0, 0, 3.0, 0, 0, 3.3 - 0.5 * 3.45])
    np.testing.assert_allclose(learner.itpm.q_values[1], [0, 0, 0, 3.0 - 0.5 * 3.45, 0, 2.7])
    assert learner.itpm.traces[1].tolist() == [0, 0, 0, 1.0, 0, 0]


@pytest.mark.parametrize("action_mode", ["continuous", "discrete"])
@pytest.mark.parametrize(("x0", "choice"), [((0.2, 0.2), 2), ((0.8, 0.2), 3)])
def test_a_new_unit_follows_the_reflex(action_mode, x0, choice):
    learner = _learner(action_mode)
    learner.start(np.array(x0))
    assert learner.itpm.q_values.shape == (1, 6)
    np.testing.assert_array_equal(learner.itpm.q_values[0], [0, 0, 0, 0, 0, 3.0])  # f = 0: f k_q = 0
    assert learner.pair == (0, R, 0.0, 0.0) and learner.robot.reflex_choice == choice
    assert learner.action_value == STEER[choice]
    assert learner.itpm.traces[0, R] == 1.0


def test_the_continuous_selection_by_hand():
    x = np.array([0.8, 0.2])  # the reflex turns here (action 3, 15°)
    learner = _with_row(_learner("continuous"), [1.0, 2.0, 3.0, 2.5, 0.0, 3.5])
    chosen = learner._select_with_reflex(0, x)  # R leads: the reflex's action, exactly, one trace
    assert chosen == (Pair(0, R, 0.0, 0.0), True, 3.5, 3)
    learner.itpm.q_values[0, R] = 2.9  # l = 2 leads: section 3.2 over the fixed actions alone
    chosen = learner._select_with_reflex(0, x)
    # left = 1 / (2 + (3 − 2)²) = 1/3, right = 1 / (2 + 0.5²) = 4/9
    assert chosen.pair[:2] == (0, 2) and chosen.reflex_choice == -1
    assert chosen.pair.right == pytest.approx(4 / 9) and chosen.pair.left == pytest.approx(1 / 3)
    assert chosen.q_value == pytest.approx((3 + 4 / 9 * 2.5 + 1 / 3 * 2) / (1 + 4 / 9 + 1 / 3))
    learner._commit(chosen.pair, True, chosen.reflex_choice)
    assert learner.action_value == pytest.approx(15 * 4 / 9 - 15 / 3)  # a_2 + right · 15 − left · 15


def test_the_discrete_selection_and_exploration_by_hand():
    x = np.array([0.8, 0.2])
    learner = _with_row(_learner(), [1.0, 2.0, 3.0, 2.5, 0.0, 3.5])
    assert learner._select_with_reflex(0, x) == (Pair(0, R, 0.0, 0.0), True, 3.5, 3)
    learner.itpm.q_values[0, R] = 1.0
    assert learner._select_with_reflex(0, x) == (Pair(0, 2, 0.0, 0.0), True, 3.0, -1)
    # ε = 1: uniform over the M + 1 actions, R among them, greedy only where Q is the largest
    explorer = _with_row(_learner(exploration_rate=1.0), [1.0, 2.0, 3.0, 2.5, 0.0, 1.0])
    drawn = [explorer._select_with_reflex(0, x) for _ in range(300)]
    assert {one.pair.best for one in drawn} == set(range(6))
    assert all(one.greedy == (one.pair.best == 2) for one in drawn)
    assert all(one.reflex_choice == (3 if one.pair.best == R else -1) for one in drawn)


@pytest.mark.parametrize("reward_mode", ["discounted", "average"])
def test_the_td_update_of_the_reflexs_column_by_hand(reward_mode):
    # k_q = 3, f = 0, α = 0.1, γ = 0.95, z = 0.1: unit 0 on R; at x1 (inside) R is selected again, Q 3
    # discounted δ = 0.1 + 0.95 · 3 − 3 = −0.05; average (ρ = 0) δ = 0.1 + 3 − 3 = 0.1; e(0, R) = 1
    learner = _learner(reward_mode=reward_mode, learning_rate=0.1, gamma=0.95)
    learner.start(np.array([0.2, 0.2]))
    delta = learner.step(0.1, np.array([0.8, 0.2]))
    expected = -0.05 if reward_mode == "discounted" else 0.1
    assert delta == pytest.approx(expected)
    assert learner.itpm.q_values[0, R] == pytest.approx(3.0 + 0.1 * expected)
    np.testing.assert_array_equal(learner.itpm.q_values[0, :R], 0.0)  # the fixed actions untouched
    assert learner.pair == (0, R, 0.0, 0.0) and learner.action_value == STEER[3]  # the reflex turns at x1


def _two_units(action_mode: str) -> TDLearner:
    # ς = 0.5 with R; units fixed where they are made (δ = δ_r = 0): 0 at (0.2, 0.2), 1 at (0.3, 0.2) (a
    # failure state inside 0's field), joined by an edge
    learner = _learner(action_mode, neighbor_smoothing=0.5, nearest_lr=0.0, neighbor_lr=0.0)
    learner.start(np.array([0.2, 0.2]))
    learner.step(-3.0, np.array([0.3, 0.2]), failure=True)
    learner.itpm.add_edge(0, 1)
    learner.itpm.q_values[:2] = [[0, 0, 3.0, 0, 0, 2.0], [0, 0, 1.0, 0, 0, 4.0]]
    return learner


@pytest.mark.parametrize("action_mode", ["continuous", "discrete"])
def test_with_smoothing_r_is_selected_on_the_blended_values_by_hand(action_mode):
    # at x = (0.22, 0.2): σ = ς · 0.1 = 0.05, g_0 = exp(−0.02² / (2σ²)) = exp(−0.08), g_1 = exp(−1.28);
    # Q̃(x, 2) = 3 w_0 + w_1, Q̃(x, R) = 2 w_0 + 4 w_1: R leads once w_1 > 1/4 (here w_1 = 0.2315: action 2);
    # at x = (0.26, 0.2) (d_0 = 0.06, d_1 = 0.04) w_1 = 0.5987: R, the reflex's action there (2)
    learner = _two_units(action_mode)
    # (the nearest unit b' is 0, then 1: the weights are the same, both units having σ = 0.05)
    cases = (((0.22, 0.2), 0, 1 / (1 + np.exp(1.2)), 2), ((0.26, 0.2), 1, 1 / (1 + np.exp(-0.4)), R))
    for x, nearest, w1, best in cases:
        row = learner._smoothed_row(nearest, 1 - nearest, np.array(x))
        np.testing.assert_allclose(row[[2, R]], [3 * (1 - w1) + w1, 2 * (1 - w1) + 4 * w1])
        chosen = learner._select_with_reflex(nearest, np.array(x), q=row)
        assert chosen.pair[:2] == (nearest, best) and chosen.reflex_choice == (2 if best == R else -1)


def test_with_smoothing_the_td_update_of_r_is_shared_by_the_weights_by_hand():
    # the pair (1, R) chosen at x = (0.26, 0.2), w = (0.4013, 0.5987) for units 0, 1: Q̃(x, R) = 2 w_0 + 4 w_1;
    # the next step terminates with z = 0: δ = −Q̃(x, R), ΔQ(j, R) = α δ w_j (α = 0.1, e(j, R) = w_j)
    learner = _two_units("discrete")
    x = np.array([0.26, 0.2])
    seen = learner._perceive(x, False, x)
    learner.itpm.self_organize(x, seen.nearest, seen.second, seen.new_unit)
    learner._commit(seen.pair, seen.greedy, seen.reflex_choice)
    learner.robot.advance_blend()
    w1 = 1 / (1 + np.exp(-0.4))
    q_r = 2 * (1 - w1) + 4 * w1
    assert learner.pair == (1, R, 0.0, 0.0) and seen.q_value == pytest.approx(q_r)  # b' = 1 is nearest
    before = learner.itpm.q_values[:2, R].copy()
    delta = learner.step(0.0, x, terminated=True)
    assert delta == pytest.approx(-q_r)
    np.testing.assert_allclose(
        learner.itpm.q_values[:2, R] - before, [0.1 * delta * (1 - w1), 0.1 * delta * w1]
    )


def test_with_smoothing_predict_selects_as_learning_does():
    learner = _two_units("continuous")
    obs = np.array([[0.22, 0.2], [0.26, 0.2]])
    values, best, inside = learner.greedy_actions(obs)
    assert inside.all() and best.tolist() == [2, 2] and values.tolist() == [0.0, 0.0]  # R: the reflex's 2
    learner.itpm.q_values[1, R] = 0.0  # R no longer leads anywhere: a fixed action, blended (3.2)
    assert learner.greedy_actions(obs)[1].tolist() == [2, 2]


def test_the_env_gets_the_reflexs_action_on_r():
    robot = Robot(pair=Pair(0, R, 0.0, 0.0), reflex_choice=3, action_value=15.0)
    other = Robot(pair=Pair(1, 1, 0.0, 0.0), action_value=-15.0)
    read = action_reader([robot, other], spaces.Discrete(5, start=1), reflex_column=R)
    np.testing.assert_array_equal(read(), [4, 2])  # the reflex's 3 and the fixed 1, each + start
    box = action_reader([robot], spaces.Box(-1.0, 1.0, (1,), np.float32), reflex_column=R)
    np.testing.assert_array_equal(box(), [[15.0]])


@pytest.mark.parametrize("r_value", [3.5, 2.5])
def test_predict_selects_over_the_fixed_actions_and_r(r_value):
    # one unit whose fixed action 2 has Q 3: with Q(0, R) = 3.5 predict follows the reflex wherever it goes,
    # with 2.5 it keeps action 2
    model, reflex, obs = one_unit_model([0.0, 0.0, 3.0, 0.0, 0.0, r_value], reflex_as_action=True)
    assert int(model.predict(obs, deterministic=True)[0]) == 2
    reflex.turn = True
    assert int(model.predict(obs, deterministic=True)[0]) == (3 if r_value > 3 else 2)


def test_false_is_the_papers_learner_and_state():
    runs = []
    for extra in ({}, {"reflex_as_action": False}):
        kwargs = learner_kwargs(other_q_fraction=0.0, receptive_field=0.2, initial_q=3.0)
        learner = TDLearner(2, STEER, "continuous", reflex_index=_reflex, seed=0, **kwargs, **extra)
        runs.append(random_walk(learner, 4, 200)[0])
        assert set(learner.get_state()) == STATE_KEYS and learner.itpm.q_values.shape[1] == 5
    assert runs[0] == runs[1]


def _trained(action_mode: str, steps: int = 150) -> tuple[TDLearner, np.random.Generator]:
    learner = _learner(action_mode, "average", receptive_field=0.2, other_q_fraction=0.5)
    return learner, random_walk(learner, 2, steps, failure_rate=0.05)[1]


@pytest.mark.parametrize("action_mode", ["continuous", "discrete"])
def test_a_state_round_trip_keeps_the_reflexs_choice_and_continues_identically(action_mode):
    a, rng = _trained(action_mode)
    assert (a.itpm.q_values.argmax(axis=1) == R).any() and (a.itpm.q_values.argmax(axis=1) < R).any()
    state = a.get_state()
    assert set(state) == STATE_KEYS | {"reflex_choice"}
    b = _learner(action_mode, "average", receptive_field=0.2, other_q_fraction=0.5)
    b.set_state(state)
    assert (b.pair, b.robot.reflex_choice, b.action_value) == (a.pair, a.robot.reflex_choice, a.action_value)
    for _ in range(100):
        z, x = float(rng.choice([0.1, -3.0])), rng.random(2)
        assert a.step(z, x) == b.step(z, x)
        assert a.action_value == b.action_value
    np.testing.assert_array_equal(b.itpm.q_values, a.itpm.q_values)


@pytest.mark.parametrize(
    ("bad", "words"),
    [
        (lambda state: np.array([5]), "expected an action index in"),  # beyond M
        (lambda state: np.array([-1]), "expected an action index in"),  # the pair is R: a choice is needed
        (lambda state: np.array([2], dtype=np.int32), "expected a int64 array"),
        (lambda state: np.array([2, 2]), "of shape"),  # one per robot
    ],
)
def test_a_bad_reflex_choice_entry_is_refused_by_name(bad, words):
    learner = _learner()
    learner.start(np.array([0.2, 0.2]))  # the pair is (0, R)
    state = learner.get_state()
    assert state["reflex_choice"].tolist() == [2]
    state["reflex_choice"] = bad(state)
    with pytest.raises(InvalidMapStateError, match=f"entry 'reflex_choice'.*{words}"):
        learner.check_state(state)
    del state["reflex_choice"]
    with pytest.raises(InvalidMapStateError, match=r"missing \['reflex_choice'\]"):
        learner.check_state(state)


def test_a_choice_without_the_reflexs_pair_and_a_blend_weight_on_r_are_refused():
    learner = _with_row(_learner("continuous"), [1.0, 2.0, 3.0, 2.5, 0.0, 0.0])
    learner.step(0.0, np.array([0.3, 0.2]))  # a fixed action now: the choice must be -1
    state = learner.get_state()
    assert state["action_index"] < R and state["reflex_choice"].tolist() == [-1]
    state["reflex_choice"] = np.array([2])
    with pytest.raises(InvalidMapStateError, match="entry 'reflex_choice'"):
        learner.check_state(state)
    state = {**learner.get_state(), "action_index": R, "left": 0.25, "reflex_choice": np.array([2])}
    with pytest.raises(InvalidMapStateError, match="a blend weight toward a missing neighbour"):
        learner.check_state(state)
    plain = TDLearner(2, STEER, "continuous", reflex_index=_reflex, seed=0, **learner_kwargs())
    plain.start(np.array([0.2, 0.2]))
    with pytest.raises(InvalidMapStateError, match=r"unknown \['reflex_choice'\]"):
        plain.check_state({**plain.get_state(), "reflex_choice": np.array([-1])})


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"neighbor_smoothing": 0.5, "reflex_action_lead": 0.3},
        {"reflex_action_lead": 0.3, "reflex_lead_at_failures": False},
        {"neighbor_smoothing": 0.5, "reflex_action_lead": 0.3, "reflex_yields_at_failures": True},
    ],
)
def test_a_model_with_the_reflexs_column_saves_loads_and_resumes_exactly_with_two_envs(tmp_path, options):
    _, half, resumed = resumed_with_two_envs(tmp_path, reflex_as_action=True, **options)
    assert resumed.reflex_as_action and resumed.policy.learner.reflex_as_action
    assert resumed.policy.itpm.q_values.shape[1] == 6
    choices = [robot.reflex_choice for robot in half.policy.learner.robots]
    assert [robot["reflex_choice"] for robot in resumed.loaded_robots] == choices


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"reflex_as_action": "yes"}, "reflex_as_action must be False .* or True"),
        ({"reflex_as_action": 1}, "reflex_as_action must be False .* or True"),
        ({"reflex_as_action": True, "exploration_bonus": 0.5}, "reflex_as_action and exploration_bonus"),
        (
            {"reflex_as_action": True, "replay_size": 10, "replay_updates": 1},
            "reflex_as_action and replay_size/replay_updates cannot be",
        ),
        ({"reflex_as_action": True, "reflex_advice": 1.0}, "reflex_as_action and reflex_advice cannot be"),
        ({"reflex_as_action": True, "reflex": "none"}, r"reflex_as_action and reflex='none' cannot be"),
        (
            {"reflex_action_lead": 0.3},
            r"reflex_action_lead \(μ\) is R's lead: it needs reflex_as_action=True",
        ),
        (
            {"reflex_as_action": True, "reflex_action_lead": 0.0},
            r"reflex_action_lead \(μ\) must be in \(0, 1e6\]",
        ),
        ({"reflex_as_action": True, "reflex_action_lead": float("nan")}, "reflex_action_lead must be finite"),
        ({"reflex_as_action": True, "reflex_action_lead": "1"}, "reflex_action_lead must be a real number"),
        (
            {"reflex_as_action": True, "reflex_action_lead": 0.3, "reflex_lead_at_failures": "no"},
            "reflex_lead_at_failures must be True or False",
        ),
        ({"reflex_as_action": True, "reflex_lead_at_failures": False}, "it needs reflex_action_lead"),
        (
            {"reflex_as_action": True, "reflex_yields_at_failures": 1},
            "reflex_yields_at_failures must be True or False, got 1",
        ),
        (
            {"reflex_yields_at_failures": True},
            "reflex_yields_at_failures closes R's lead .* needs reflex_as_action",
        ),
    ],
)
def test_bad_values_and_combinations_are_refused(kwargs, words):
    with pytest.raises((TypeError, ValueError), match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", **kwargs)
