"""``fixed_action_optimism`` (beyond the paper; sb3_cq/learners/reflex_column.py, learner_gym round 40): the
first ε_f draw of a fixed action in a unit raises its Q-value to the unit's Q(i, R). Checked by hand on the
lift itself, on the learner's own draws and the greedy choice that follows, on the TD update, in ``predict``
(never), saved with the model, and refused where it does not apply."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from model_files import resumed_with_two_envs
from reflex_helpers import column_learner

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.reflex_column import lift_untried
from sb3_cq.learners.td import TDLearner

R = 5  # the reflex's column: M = 5
X = np.array([0.2, 0.2])


def _learner(epsilon: float, optimism: bool = True, **kwargs) -> TDLearner:
    # a new unit is Q = [0, 0, 0, 0, 0, 3] on R (reflex_helpers.column_learner)
    return column_learner(epsilon, fixed_action_optimism=optimism, **kwargs)


def test_the_lift_raises_an_untried_action_to_r_once_by_hand():
    q = np.array([[1.0, 2.0, 0.5, 4.0, 0.0, 3.5], [0.0, 0.0, 0.0, 0.0, 0.0, 9.0]])
    visits = np.zeros_like(q)
    lift_untried(q, visits, 0, 1, R)  # first draw of action 1 in unit 0: 2.0 -> Q(0, R) = 3.5
    assert q[0].tolist() == [1.0, 3.5, 0.5, 4.0, 0.0, 3.5] and visits[0, 1] == 1.0
    q[0, 1] = 0.25  # TD has valued it since
    lift_untried(q, visits, 0, 1, R)  # a second draw: only counted
    assert q[0, 1] == 0.25 and visits[0, 1] == 2.0
    lift_untried(q, visits, 0, 3, R)  # an action already above R is not lowered
    assert q[0, 3] == 4.0 and visits[0, 3] == 1.0
    assert q[1].tolist() == [0.0, 0.0, 0.0, 0.0, 0.0, 9.0] and not visits[1].any()  # another unit: untouched


@pytest.mark.parametrize("optimism", [True, False])
def test_each_draw_lifts_its_action_once_and_greedy_steps_then_take_it_by_hand(optimism):
    # ε_f = 0.5 on a unit whose R leads (Q [1, 2, 0.5, 2.5, 0, 3.5]): each step one uniform u, u < ε_f then
    # rng.integers(5). With the option a drawn action's Q becomes 3.5 on its first draw (none is above R
    # here); the greedy choice is then the lowest lifted index (a tie with R goes to the fixed action).
    # Without it the row never changes and the greedy choice stays R (the draws are the same)
    learner = _learner(0.5, optimism)
    learner.start(X)
    start = [1.0, 2.0, 0.5, 2.5, 0.0, 3.5]
    learner.itpm.q_values[0] = start
    rng = copy.deepcopy(learner.rng)
    drawn: list[int] = []
    for _ in range(12):
        chosen = learner._select_with_reflex(0, X)
        if rng.random() < 0.5:
            tried = int(rng.integers(5))
            drawn.append(tried)
            assert chosen.pair == (0, tried, 0.0, 0.0) and not chosen.greedy
            assert chosen.q_value == (3.5 if optimism else start[tried])
        else:
            assert chosen.greedy
            expected = min(drawn) if optimism and drawn else R
            assert chosen.pair.best == expected
    assert drawn  # some steps explored
    expected_row = [3.5 if optimism and a in drawn else start[a] for a in range(5)] + [3.5]
    assert learner.itpm.q_values[0].tolist() == expected_row
    counts = np.bincount(drawn, minlength=6).astype(float)
    assert learner.itpm.visits[0].tolist() == (counts.tolist() if optimism else [0.0] * 6)


def test_td_values_the_lifted_action_from_r_by_hand():
    # ε_f = 1, α = 0.5, γ = 0.95: start on R (a new unit, Q [0, 0, 0, 0, 0, 3]); the next selection draws l
    # and lifts Q(0, l) to 3, so Q(i', a') = 3 and δ = 0.1 + 0.95 · 3 − 3 (against −2.9 without the lift)
    learner = _learner(1.0, learning_rate=0.5, gamma=0.95)
    learner.start(X)
    rng = copy.deepcopy(learner.rng)
    rng.random()
    l_next = int(rng.integers(5))
    delta = learner.step(0.1, np.array([0.25, 0.2]))
    assert delta == pytest.approx(0.1 + 0.95 * 3.0 - 3.0)
    assert learner.pair == (0, l_next, 0.0, 0.0)
    assert learner.itpm.q_values[0, l_next] == 3.0 and learner.itpm.visits[0, l_next] == 1.0
    assert learner.itpm.q_values[0, R] == pytest.approx(3.0 + 0.5 * delta)


def test_predict_never_lifts():
    learner = _learner(1.0)
    learner.start(X)
    learner.itpm.q_values[0] = [1.0, 2.0, 0.5, 2.5, 0.0, 3.5]
    chosen = learner._select_with_reflex(0, X, explore=False)
    assert chosen.pair == (0, R, 0.0, 0.0)
    assert learner.itpm.q_values[0].tolist() == [1.0, 2.0, 0.5, 2.5, 0.0, 3.5]
    assert not learner.itpm.visits.any()


def test_a_model_with_it_saves_loads_and_resumes_exactly_with_two_envs(tmp_path):
    _, _, resumed = resumed_with_two_envs(
        tmp_path, ("positions", "q_values", "traces", "visits"), reflex_as_action=True,
        fixed_action_exploration=0.2, fixed_action_optimism=True,
    )  # fmt: skip
    assert resumed.fixed_action_optimism is True and resumed.policy.learner.fixed_action_optimism is True
    assert resumed.policy.itpm.visits.sum() > 0  # the draws' counts came back with the map


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        (
            {"reflex_as_action": True, "fixed_action_exploration": 0.1, "fixed_action_optimism": 1},
            "fixed_action_optimism must be True or False, got 1",
        ),
        (
            {"reflex_as_action": True, "fixed_action_optimism": True},
            "fixed_action_optimism lifts a fixed action when ε_f first draws it: it needs"
            " fixed_action_exploration > 0",
        ),
        (
            {
                "reflex_as_action": True,
                "fixed_action_exploration": 0.1,
                "fixed_action_optimism": True,
                "neighbor_smoothing": 0.5,
            },
            "fixed_action_optimism and neighbor_smoothing cannot be combined",
        ),
    ],
)
def test_bad_values_and_combinations_are_refused(kwargs, words):
    with pytest.raises((TypeError, ValueError), match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", **kwargs)
