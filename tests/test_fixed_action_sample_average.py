"""``fixed_action_sample_average`` (beyond the paper; sb3_cq/learners/reflex_column.py, learner_gym round 44):
the TD update of an ε_f step moves Q(i, a) by δ / N(i, a) while that is more than α. Checked by hand on the
rate itself, on the learner's TD update after a draw, against the paper's update without it, in ``predict``
(never), saved with the model, and refused where it does not apply."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from model_files import resumed_with_two_envs
from reflex_helpers import column_learner

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.reflex_column import average_explored
from sb3_cq.learners.td import TDLearner

R = 5  # the reflex's column: M = 5
X = np.array([0.2, 0.2])


def _learner(epsilon: float, average: bool = True, **kwargs) -> TDLearner:
    # a new unit is Q = [0, 0, 0, 0, 0, 3] on R (reflex_helpers.column_learner)
    return column_learner(epsilon, fixed_action_sample_average=average, **kwargs)


@pytest.mark.parametrize(
    ("before", "rate", "added"),
    [(0, 0.1, 0.9), (3, 0.1, 0.15), (9, 0.1, 0.0), (19, 0.1, 0.0), (1, 0.5, 0.0), (0, 0.5, 0.5)],
)
def test_the_rate_is_one_over_the_count_while_above_alpha_by_hand(before, rate, added):
    # the update is counted first (N = before + 1); the TD update already moved Q by α δ, so the option adds
    # (1/N − α) δ while 1/N > α: N = 1 at α 0.1 adds 0.9 δ, N = 4 adds 0.15 δ, N = 10 (1/N = α) nothing
    q = np.array([[1.0, 2.0, 0.5, 4.0, 0.0, 3.5]])
    visits = np.zeros_like(q)
    visits[0, 1] = before
    average_explored(q, visits, 0, 1, 2.0, rate)
    assert q[0, 1] == pytest.approx(2.0 + added * 2.0)
    assert q[0, [0, 2, 3, 4, 5]].tolist() == [1.0, 0.5, 4.0, 0.0, 3.5] and visits[0, 1] == before + 1


@pytest.mark.parametrize("average", [True, False])
def test_an_explored_action_is_valued_by_its_own_target_by_hand(average):
    # ε_f = 1, α = 0.5, γ = 0.95 (test_fixed_action_exploration's case): start on R (Q [0, 0, 0, 0, 0, 3]),
    # the next step draws l; from (0, l) δ = 0.1 (every fixed action still 0). Its first update (N = 1) moves
    # Q(0, l) by δ / 1 = 0.1 with the option, by α δ = 0.05 without; R's own update is the paper's either way.
    # N counts the updates: the draw at x' of the third step is not counted yet
    learner = _learner(1.0, average, learning_rate=0.5, gamma=0.95)
    learner.start(X)
    rng = copy.deepcopy(learner.rng)
    rng.random()
    l_next = int(rng.integers(5))
    rng.random()
    l_after = int(rng.integers(5))
    delta = learner.step(0.1, np.array([0.25, 0.2]))
    assert delta == pytest.approx(0.1 + 0.95 * 0.0 - 3.0)
    assert learner.itpm.q_values[0, R] == pytest.approx(3.0 + 0.5 * delta)
    assert learner.pair == (0, l_next, 0.0, 0.0)
    delta2 = learner.step(0.1, np.array([0.3, 0.2]))
    assert learner.pair.best == l_after
    assert delta2 == pytest.approx(0.1)
    assert learner.itpm.q_values[0, l_next] == pytest.approx(0.1 if average else 0.05)
    counted = np.bincount([l_next], minlength=6).astype(float)
    assert learner.itpm.visits[0].tolist() == (counted.tolist() if average else [0.0] * 6)


def test_a_greedy_step_keeps_the_papers_rate():
    # ε_f = 0: no draw, so the option changes nothing (the same Q-values as without it, step for step)
    with_it, without = _learner(0.0, True, learning_rate=0.5), _learner(0.0, False, learning_rate=0.5)
    for learner in (with_it, without):
        learner.start(X)
        learner.itpm.q_values[0] = [1.0, 2.0, 0.5, 2.5, 0.0, 0.2]  # a fixed action leads: the blend's l
        for k in range(5):
            learner.step(0.1 * k, np.array([0.2 + 0.01 * k, 0.2]))
    np.testing.assert_array_equal(with_it.itpm.q_values, without.itpm.q_values)


def test_predict_never_counts():
    learner = _learner(1.0)
    learner.start(X)
    before = learner.itpm.visits.copy()
    learner._select_with_reflex(0, X, explore=False)
    np.testing.assert_array_equal(learner.itpm.visits, before)


def test_a_model_with_it_saves_loads_and_resumes_exactly_with_two_envs(tmp_path):
    _, _, resumed = resumed_with_two_envs(
        tmp_path, ("positions", "q_values", "traces", "visits"), reflex_as_action=True,
        fixed_action_exploration=0.2, fixed_action_sample_average=True,
    )  # fmt: skip
    assert resumed.fixed_action_sample_average is True
    assert resumed.policy.learner.fixed_action_sample_average is True
    assert resumed.policy.itpm.visits.sum() > 0  # the draws' counts came back with the map


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        (
            {"reflex_as_action": True, "fixed_action_exploration": 0.1, "fixed_action_sample_average": "yes"},
            "fixed_action_sample_average must be True or False, got 'yes'",
        ),
        (
            {"reflex_as_action": True, "fixed_action_sample_average": True},
            "fixed_action_sample_average averages the TD targets of ε_f's draws: it needs"
            " fixed_action_exploration > 0",
        ),
        (
            {
                "reflex_as_action": True,
                "fixed_action_exploration": 0.1,
                "fixed_action_sample_average": True,
                "neighbor_smoothing": 0.5,
            },
            "fixed_action_sample_average and neighbor_smoothing cannot be combined",
        ),
        (
            {
                "reflex_as_action": True,
                "fixed_action_exploration": 0.1,
                "fixed_action_sample_average": True,
                "fixed_action_optimism": True,
            },
            "fixed_action_optimism and fixed_action_sample_average cannot be combined",
        ),
    ],
)
def test_bad_values_and_combinations_are_refused(kwargs, words):
    with pytest.raises((TypeError, ValueError), match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", **kwargs)
