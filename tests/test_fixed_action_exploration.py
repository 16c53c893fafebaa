"""``fixed_action_exploration`` ε_f (beyond the paper; sb3_cq/learners/reflex_column.py, learner_options round
24): in continuous mode with the reflex's column, a step takes one of the M fixed actions at random with
probability ε_f, executed exactly. Checked by hand on the learner's own draws, on the TD update that follows,
in ``predict`` (never), as an SB3 schedule, saved with the model, and refused where it does not apply."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from model_files import resumed_with_two_envs
from reflex_helpers import STEER
from reflex_helpers import column_learner as _learner
from stable_baselines3.common.utils import LinearSchedule

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.reflex_column import near_action

R = 5  # the reflex's column: M = 5


@pytest.mark.parametrize("epsilon", [0.3, 0.7])
def test_each_selection_draws_as_the_rule_says_by_hand(epsilon):
    # a unit whose R leads (Q [1, 2, 0.5, 2.5, 0, 3.5]): each step, one uniform u from the learner's RNG;
    # u < ε_f takes the fixed action rng.integers(5), executed exactly (no blend, not greedy), else R (the
    # reflex's action 2, greedy). The same draws replayed on a copy of the RNG give every pair of 30 steps
    learner = _learner(epsilon)
    learner.start(np.array([0.2, 0.2]))
    learner.itpm.q_values[0] = [1.0, 2.0, 0.5, 2.5, 0.0, 3.5]
    rng = copy.deepcopy(learner.rng)
    explored = 0
    for _ in range(30):
        chosen = learner._select_with_reflex(0, np.array([0.2, 0.2]))
        if rng.random() < epsilon:
            tried = int(rng.integers(5))
            assert (chosen.pair, chosen.greedy, chosen.reflex_choice) == ((0, tried, 0.0, 0.0), False, -1)
            assert chosen.q_value == learner.itpm.q_values[0, tried]
            learner._commit(chosen.pair, chosen.greedy, chosen.reflex_choice)
            assert learner.action_value == STEER[tried]  # exactly the fixed action
            explored += 1
        else:
            expected = ((0, R, 0.0, 0.0), True, 3.5, 2)
            assert (chosen.pair, chosen.greedy, chosen.q_value, chosen.reflex_choice) == expected
    assert 0 < explored < 30


def test_an_explored_action_is_valued_by_td_by_hand():
    # ε_f = 1, α = 0.5, γ = 0.95: start on R (a new unit, Q [0, 0, 0, 0, 0, 3]); the next step explores the
    # fixed action l drawn by the RNG. δ = z + γ Q(0, R) − Q(0, R) for the first step (R → x' in the same
    # unit, whose selection explores l: Q(i', a') = Q(0, l) = 0), then the step from (0, l)
    learner = _learner(1.0, learning_rate=0.5, gamma=0.95)
    learner.start(np.array([0.2, 0.2]))
    assert learner.pair == (0, R, 0.0, 0.0)
    rng = copy.deepcopy(learner.rng)
    rng.random()
    l_next = int(rng.integers(5))
    delta = learner.step(0.1, np.array([0.25, 0.2]))
    assert delta == pytest.approx(0.1 + 0.95 * 0.0 - 3.0)  # Q(i', a') is the explored action's 0
    assert learner.pair == (0, l_next, 0.0, 0.0) and learner.action_value == STEER[l_next]
    q_r = 3.0 + 0.5 * delta
    assert learner.itpm.q_values[0, R] == pytest.approx(q_r)
    assert learner.itpm.traces[0, l_next] == 0.0  # its trace is set by the next TD update (6.1)
    # the second step, from (0, l): every fixed action is still 0 (f = 0, none updated), so δ = 0.1, and the
    # explored action gets its own trace and update: Q(0, l) = α δ
    delta2 = learner.step(0.1, np.array([0.3, 0.2]))
    assert delta2 == pytest.approx(0.1)
    assert learner.itpm.traces[0, l_next] == 1.0
    assert learner.itpm.q_values[0, l_next] == pytest.approx(0.5 * 0.1)


def test_predict_never_explores_and_zero_is_the_papers_selection():
    learner = _learner(1.0)
    learner.start(np.array([0.2, 0.2]))
    learner.itpm.q_values[0] = [1.0, 2.0, 0.5, 2.5, 0.0, 3.5]
    state = copy.deepcopy(learner.rng.bit_generator.state)
    chosen = learner._select_with_reflex(0, np.array([0.2, 0.2]), explore=False)
    assert chosen.pair == (0, R, 0.0, 0.0) and learner.rng.bit_generator.state == state  # no draw
    plain = _learner(0.0)
    plain.start(np.array([0.2, 0.2]))
    plain.itpm.q_values[0] = [1.0, 2.0, 0.5, 2.5, 0.0, 3.5]
    state = copy.deepcopy(plain.rng.bit_generator.state)
    assert plain._select_with_reflex(0, np.array([0.2, 0.2])).pair == (0, R, 0.0, 0.0)
    assert plain.rng.bit_generator.state == state  # ε_f = 0 draws nothing: the selection of round 14


def test_a_schedule_sets_each_steps_value_and_ends_where_learning_stopped():
    schedule = LinearSchedule(0.4, 0.0, 1.0)
    model = ContinuousActionQ(
        "ITPMPolicy", "WallFollowing-v1", reflex_as_action=True, fixed_action_exploration=schedule, seed=0
    )
    assert model.policy.learner.fixed_action_exploration == pytest.approx(0.4)  # progress 1 at construction
    seen = []
    original = model.policy.learner.set_fixed_action_exploration

    def spy(value: float) -> None:
        seen.append(value)
        original(value)

    model.policy.learner.set_fixed_action_exploration = spy
    model.learn(100)
    assert len(seen) >= 100 and seen[0] == pytest.approx(0.4) and seen == sorted(seen, reverse=True)
    final = schedule(model._current_progress_remaining)
    assert model.policy.learner.fixed_action_exploration == pytest.approx(final)


@pytest.mark.parametrize("radius", [None, 1])
def test_a_model_with_it_saves_loads_and_resumes_exactly_with_two_envs(tmp_path, radius):
    _, _, resumed = resumed_with_two_envs(
        tmp_path, reflex_as_action=True, reflex_action_lead=0.3, fixed_action_exploration=0.1,
        fixed_action_exploration_radius=radius,
    )  # fmt: skip
    assert resumed.fixed_action_exploration == 0.1 and resumed.policy.learner.fixed_action_exploration == 0.1
    assert resumed.fixed_action_exploration_radius == radius
    assert resumed.policy.learner.fixed_action_exploration_radius == radius


@pytest.mark.parametrize(
    ("centre", "radius", "candidates"),
    [(2, 1, [1, 3]), (2, 2, [0, 1, 3, 4]), (0, 2, [1, 2]), (4, 1, [3]), (3, 9, [0, 1, 2, 4])],
)
def test_near_action_draws_uniformly_around_the_centre_itself_excluded(centre, radius, candidates):
    rng = np.random.default_rng(5)
    replay = copy.deepcopy(rng)
    drawn = [near_action(centre, radius, 5, rng) for _ in range(200)]
    assert drawn == [candidates[int(replay.integers(len(candidates)))] for _ in range(200)]
    assert sorted(set(drawn)) == candidates  # each candidate is reached, nothing else


@pytest.mark.parametrize("leader", ["R", "fixed"])
def test_with_a_radius_each_exploratory_step_is_next_to_the_executed_action_by_hand(leader):
    # r_f = 1, ε_f = 0.5. R leading (Q(0, R) = 3.5): the greedy choice executes the reflex's action 2, so an
    # exploratory step draws among {1, 3}; a fixed action leading (Q(0, R) = 0.2, argmax Q(0, 3) = 2.5): the
    # blend's best action is 3, so {2, 4}. Each step: one uniform u; u < ε_f then rng.integers(2), else greedy
    learner = _learner(0.5, fixed_action_exploration_radius=1)
    learner.start(np.array([0.2, 0.2]))
    learner.itpm.q_values[0] = [1.0, 2.0, 0.5, 2.5, 0.0, 3.5 if leader == "R" else 0.2]
    candidates = [1, 3] if leader == "R" else [2, 4]
    greedy = learner._select_with_reflex(0, np.array([0.2, 0.2]), explore=False)
    rng = copy.deepcopy(learner.rng)
    explored = 0
    for _ in range(40):
        chosen = learner._select_with_reflex(0, np.array([0.2, 0.2]))
        if rng.random() < 0.5:
            tried = candidates[int(rng.integers(2))]
            assert (chosen.pair, chosen.greedy, chosen.reflex_choice) == ((0, tried, 0.0, 0.0), False, -1)
            assert chosen.q_value == learner.itpm.q_values[0, tried]
            explored += 1
        else:
            assert chosen == greedy  # the greedy selection, blend and all
    assert 0 < explored < 40
    assert greedy.pair.best == (R if leader == "R" else 3)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"reflex_as_action": True, "fixed_action_exploration": 1.5}, r"expected a number in \[0, 1\]"),
        ({"reflex_as_action": True, "fixed_action_exploration": True}, r"expected a number in \[0, 1\]"),
        ({"reflex_as_action": True, "fixed_action_exploration": float("nan")}, r"a number in \[0, 1\]"),
        (
            {"reflex_as_action": True, "fixed_action_exploration": lambda progress: 2.0},
            r"the fixed_action_exploration schedule's value at progress_remaining 1.0 is 2.0",
        ),
        ({"fixed_action_exploration": 0.1}, r"tries the fixed actions R hides: it needs reflex_as_action"),
        (
            {"reflex_as_action": True, "fixed_action_exploration": 0.1, "action_mode": "discrete"},
            r"in discrete mode exploration_rate \(ε\) already draws",
        ),
        *(
            (
                {
                    "reflex_as_action": True,
                    "fixed_action_exploration": 0.1,
                    "fixed_action_exploration_radius": r,
                },
                r"fixed_action_exploration_radius \(r_f\) must be an integer >= 1",
            )
            for r in (0, -1, 1.5, True, "2", np.float64(2.0))
        ),
        (
            {"reflex_as_action": True, "fixed_action_exploration_radius": 1},
            r"r_f\) says where ε_f draws: it needs fixed_action_exploration > 0",
        ),
    ],
)
def test_bad_values_and_combinations_are_refused(kwargs, words):
    with pytest.raises((TypeError, ValueError), match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", **kwargs)
