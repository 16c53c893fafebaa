"""The count-based exploration bonus (``exploration_bonus`` c, beyond the paper): the selection by
Q(i, ϱ) + c / √(1 + N(i, ϱ)) against hand computations, the visit counts N after known steps, the counts
growing with the map, shared by several robots and saved with the state and the model file, c = 0 leaving
the paper's learner as it is, and bad values refused by name."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from model_files import resumed_with_two_envs
from stable_baselines3.common.utils import LinearSchedule
from table1 import learner_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.state import STATE_KEYS
from sb3_cq.learners.td import TDLearner
from sb3_cq.map.kernels import optimistic_select_kernel, select_kernel
from sb3_cq.map.limits import InvalidMapStateError

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]
Q_ROW = [[1.0, 2.0, 3.0, 2.5, 0.0]]
VISITS = [[0.0, 3.0, 8.0, 0.0, 0.0]]


def _learner(action_mode="discrete", reward_mode="discounted", **kwargs) -> TDLearner:
    # the reflex always picks action 2; f = 0: a new unit's other Q-values are exactly 0
    kwargs = {"other_q_fraction": 0.0, **kwargs}
    return TDLearner(
        2, STEER, action_mode, reward_mode, reflex_index=lambda x: 2, seed=0, **learner_kwargs(**kwargs)
    )


def test_the_scores_are_q_plus_c_over_root_one_plus_n_by_hand():
    q, visits = np.array(Q_ROW), np.array(VISITS)
    # c = 1.5: scores 1 + 1.5 = 2.5, 2 + 1.5/2 = 2.75, 3 + 1.5/3 = 3.5, 2.5 + 1.5 = 4.0, 0 + 1.5 = 1.5
    pair, value, greedy = optimistic_select_kernel(q, visits, 0, False, 1.0, 1.5)
    assert pair == (0, 3, 0.0, 0.0) and value == 2.5 and not greedy  # Q's own argmax is action 2
    # continuous: left = 1 / (2 + (4 − 3.5)²) = 4/9, right = 1 / (2 + (4 − 1.5)²) = 4/33 (section 3.2 on
    # the scores); Q(i', a') = (2.5 + 4/33 · 0 + 4/9 · 3) / (1 + 4/33 + 4/9) = 2277/930, Q itself, no bonus
    pair, value, greedy = optimistic_select_kernel(q, visits, 0, True, 1.0, 1.5)
    assert pair[:2] == (0, 3) and pair[2] == pytest.approx(4 / 33) and pair[3] == pytest.approx(4 / 9)
    assert value == pytest.approx(2277 / 930) and not greedy
    # κ scales both weights as without the bonus
    half = optimistic_select_kernel(q, visits, 0, True, 0.5, 1.5)[0]
    assert half[2:] == pytest.approx((2 / 33, 2 / 9))


def test_a_small_bonus_keeps_the_greedy_action_and_c_0_is_the_papers_selection():
    q, visits = np.array(Q_ROW), np.array(VISITS)
    # c = 0.3: 3 + 0.1 = 3.1 against 2.5 + 0.3 = 2.8: the greedy action stays
    pair, _, greedy = optimistic_select_kernel(q, visits, 0, True, 1.0, 0.3)
    assert pair[1] == 2 and greedy
    for continuous in (False, True):
        plain, value = select_kernel(q, 0, continuous, 1.0)
        assert optimistic_select_kernel(q, visits, 0, continuous, 1.0, 0.0)[:2] == (plain, value)


def test_visit_counts_after_known_steps_and_the_greedy_flag():
    # k_q = 3, the others 0, c = 12, α = 0.1, z = 0, x' always the unit's centre (the compiled step):
    # start: a unit from the reflex, N = [0, 0, 1, 0, 0]; scores 12 for the untried actions against
    # 3 + 12/√2 = 11.49 for the reflex's, so actions 0, 1, 3, 4 are tried in turn (the first maximum).
    # Step 1's δ = 0 + γ Q(0, 0) − Q(0, 2) = −3 gives Q(0, 2) = 2.7; steps 2-4's δ are 0 (z = 0 and
    # Q(0, ·) = 0 elsewhere). Step 5 selects before its update: the reflex's 2.7 + 12/√2 = 11.19 beats the
    # tried 0 + 12/√2 = 8.49; its δ = γ · 2.7 − Q(0, 4) = 2.565 reaches Q(0, 2) through e(0, 2) = (λγ)⁴.
    learner = _learner(exploration_bonus=12.0, initial_q=3.0, learning_rate=0.1)
    x = np.array([0.3, 0.3])
    learner.start(x)
    assert learner.itpm.visits.tolist() == [[0.0, 0.0, 1.0, 0.0, 0.0]]
    chosen, greedy = [], []
    for _ in range(5):
        learner.step(0.0, x)
        chosen.append(learner.pair.best)
        greedy.append(learner.greedy)
    assert chosen == [0, 1, 3, 4, 2]
    assert greedy == [False, False, False, False, True]  # Q's argmax is the reflex's action throughout
    assert learner.itpm.visits.tolist() == [[1.0, 1.0, 2.0, 1.0, 1.0]]
    assert learner.itpm.q_values[0, 2] == pytest.approx(2.7 + 0.1 * 0.95 * 2.7 * (0.7 * 0.95) ** 4)


def test_the_compiled_step_and_the_python_path_count_alike():
    # the same steps, once through the compiled step (ε = 0) and once through the Python path (ε > 0 but
    # never drawn below: the RNG's first draws are above 1e-9)
    rng = np.random.default_rng(3)
    xs = rng.random((300, 2))
    runs = []
    for epsilon in (0.0, 1e-9):
        learner = _learner(exploration_bonus=2.0, receptive_field=0.3, exploration_rate=epsilon)
        learner.start(xs[0])
        deltas = [learner.step(0.1, x) for x in xs[1:]]
        runs.append((deltas, learner.itpm.visits.copy(), learner.itpm.q_values.copy()))
    assert runs[0][0] == runs[1][0]
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    np.testing.assert_array_equal(runs[0][2], runs[1][2])
    assert runs[0][1].sum() == 300  # one selection a step, and one at start


def test_the_counts_grow_with_the_map_and_several_robots_share_them():
    learner = _learner("continuous", exploration_bonus=1.0, receptive_field=0.05)
    learner.set_n_robots(2)
    rng = np.random.default_rng(0)
    for k in range(2):
        learner.use_robot(k)
        learner.start(rng.random(2))
    for _ in range(200):
        for k in range(2):
            learner.use_robot(k)
            learner.step(0.1, rng.random(2))
    assert learner.itpm.n_units > 64  # past the initial capacity: the arrays grew
    visits = learner.itpm.visits
    assert visits.shape == (learner.itpm.n_units, 5) and visits.sum() == 2 + 2 * 200
    assert (visits.sum(axis=1) >= 1).all()  # every unit was selected at least at its creation


def _trained(seed=0, steps=150, **kwargs) -> tuple[TDLearner, np.random.Generator]:
    rng = np.random.default_rng(seed)
    learner = _learner("continuous", "average", exploration_bonus=1.5, receptive_field=0.2, **kwargs)
    learner.start(rng.random(2))
    for _ in range(steps):
        learner.step(float(rng.choice([0.1, -3.0])), rng.random(2), bool(rng.random() < 0.05))
    return learner, rng


def test_a_state_round_trip_keeps_the_counts_and_continues_identically():
    a, rng = _trained()
    state = a.get_state()
    assert set(state) == STATE_KEYS | {"visits"}
    b = _learner("continuous", "average", exploration_bonus=1.5, receptive_field=0.2)
    b.set_state(state)
    np.testing.assert_array_equal(b.itpm.visits, a.itpm.visits)
    for _ in range(100):
        z, x = float(rng.choice([0.1, -3.0])), rng.random(2)
        assert a.step(z, x) == b.step(z, x)
    np.testing.assert_array_equal(b.itpm.visits, a.itpm.visits)
    np.testing.assert_array_equal(b.itpm.q_values, a.itpm.q_values)


@pytest.mark.parametrize(
    "bad",
    [
        lambda v: -v,  # negative
        lambda v: v + 0.5,  # not a whole number
        lambda v: np.where(v > 0, np.nan, v),  # NaN
        lambda v: v[:-1],  # a row short
        lambda v: v.astype(np.int64),  # another dtype
    ],
)
def test_a_bad_visits_entry_is_refused_by_name(bad):
    a, _ = _trained(steps=30)
    state = a.get_state()
    state["visits"] = bad(state["visits"] + 1.0)
    with pytest.raises(InvalidMapStateError, match="entry 'visits'"):
        a.check_state(state)


def test_c_0_keeps_no_counts_and_writes_the_papers_state():
    learner = _learner("continuous")  # exploration_bonus not given: 0
    assert learner.td_rule.exploration_bonus == 0.0
    rng = np.random.default_rng(1)
    learner.start(rng.random(2))
    for _ in range(100):
        learner.step(0.1, rng.random(2))
    assert not learner.itpm.visits.any() and set(learner.get_state()) == STATE_KEYS
    explicit = _learner("continuous", exploration_bonus=0.0)
    rng = np.random.default_rng(1)
    explicit.start(rng.random(2))
    for _ in range(100):
        explicit.step(0.1, rng.random(2))
    np.testing.assert_array_equal(explicit.itpm.q_values, learner.itpm.q_values)


@pytest.mark.parametrize(
    ("value", "words"),
    [
        (-0.5, r"exploration_bonus \(c\) is -0.5: expected a finite number >= 0"),
        (float("nan"), r"exploration_bonus \(c\) is nan"),
        (math.inf, r"exploration_bonus \(c\) is inf"),
        ("1", r"exploration_bonus \(c\) is '1'"),
        (True, r"exploration_bonus \(c\) is True"),
        (lambda progress: -1.0, "exploration_bonus schedule's value at progress_remaining 1.0 is -1.0"),
    ],
)
def test_bad_exploration_bonuses_are_refused(value, words):
    with pytest.raises(ValueError, match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", exploration_bonus=value)


def test_a_model_with_counts_saves_loads_and_resumes_exactly_with_two_envs(tmp_path):
    arrays = ("positions", "q_values", "traces", "visits")
    straight, _, resumed = resumed_with_two_envs(tmp_path, arrays, exploration_bonus=2.0)
    assert resumed.exploration_bonus == 2.0 and resumed.policy.learner.exploration_bonus == 2.0
    assert straight.policy.itpm.visits.sum() > 600  # 600 steps' selections, and each episode's start


def test_a_schedule_drives_the_bonus_and_is_saved(tmp_path):
    model = ContinuousActionQ(
        "ITPMPolicy", gym.make("WallFollowing-v1"), seed=0, exploration_bonus=LinearSchedule(2.0, 0.0, 1.0)
    )
    assert model.policy.learner.exploration_bonus == 2.0  # at progress 1
    model.learn(300)
    learner = model.policy.learner
    assert learner.exploration_bonus == 0.0 and learner.counts_visits  # c where learning stopped
    counted = learner.itpm.visits.sum()
    assert 0 < counted <= 302  # counted while c > 0 (300 steps, 2 episode starts)
    model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip")
    assert loaded.exploration_bonus(0.5) == pytest.approx(1.0)
    assert loaded.policy.itpm.visits.sum() == counted
