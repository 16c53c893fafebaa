"""``reflex_yields_at_failures`` (beyond the paper; sb3_cq/learners/reflex_column.py, learner_options round
20): at a failure, after its TD update, every unit that had a trace before x' closes R's lead over its best
fixed action in proportion to its trace on R. Checked by hand on the closing rule itself and on two learning
steps in both reward modes, and against the same steps without the option (the TD update is unchanged)."""

from __future__ import annotations

import numpy as np
import pytest
from table1 import learner_kwargs

from sb3_cq.learners.reflex_column import yield_reflex_lead
from sb3_cq.learners.td import TDLearner

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]
R = 5  # the reflex's column: M = 5


def _reflex(x: np.ndarray) -> int:
    # action 2 (straight) where x[0] < 0.5, else action 3
    return 2 if float(x[0]) < 0.5 else 3


def _learner(reward_mode: str, yields: bool, **kwargs) -> TDLearner:
    # k_q = 3, f = 0 (a new unit's other fixed actions exactly 0), μ = 0.3: a new unit is
    # Q = [0, 0, 3, 0, 0, 3.3] (the reflex's action at its centre at k_q, R at k_q + μ)
    kwargs = {"other_q_fraction": 0.0, "initial_q": 3.0, "learning_rate": 0.05, "gamma": 0.95, **kwargs}
    return TDLearner(
        2, STEER, "discrete", reward_mode, reflex_index=_reflex, seed=0, reflex_as_action=True,
        reflex_action_lead=0.3, reflex_yields_at_failures=yields, **learner_kwargs(**kwargs),
    )  # fmt: skip


def test_the_closing_rule_by_hand():
    # unit 0: lead 3 − 2 = 1, e(0, R) = 1 → R at its best fixed action, 2; unit 1: R (1.5) already under its
    # best fixed action (2): unchanged; unit 2: lead 5 − 4 = 1, e = 0.25 → 5 − 0.25 = 4.75; unit 3 is not
    # among the given units: unchanged although its trace is 1
    q = np.array([[1, 2, 0.5, 3.0], [1, 2, 0.5, 1.5], [4, 0, 0, 5.0], [0, 0, 0, 9.0]])
    traces = np.zeros_like(q)
    traces[:, -1] = [1.0, 0.5, 0.25, 1.0]
    before = q.copy()
    yield_reflex_lead(q, traces, np.array([0, 1, 2]))
    np.testing.assert_allclose(q[:, -1], [2.0, 1.5, 4.75, 9.0])
    np.testing.assert_array_equal(q[:, :-1], before[:, :-1])  # the fixed actions are never changed


@pytest.mark.parametrize("reward_mode", ["discounted", "average"])
def test_a_failure_gives_r_up_at_once_in_the_unit_that_acted_and_in_part_before_it_by_hand(reward_mode):
    # α = 0.05, γ = 0.95, λ = 0.5, fields of 0.1 (each x below makes its own unit), ρ stays 0.
    # x0 = (0.2, 0.2): unit 0 on R. Step 1, z = 0 to x1 = (0.6, 0.2) (no failure): unit 1 on R,
    # δ1 = γ 3.3 − 3.3 (discounted) or 0 (average); e(0, R) = e(1, R) = 1: both R at 3.3 + α δ1.
    # Step 2, z = −3 to the failure state x2 = (0.2, 0.6): unit 2 on R (3.3);
    # δ2 = −3 + γ 3.3 − Q(1, R) (average: −3 + 3.3 − Q(1, R)); e(0, R) = λγ (traces decay by λγ in every
    # variant, sb3_cq.learners.td), e(1, R) = 1,
    # e(2, R) = 1: each Q(j, R) += α δ2 e(j, R). Then the closing: unit 1 (e = 1) to its best fixed action 3;
    # unit 0 by e(0, R) times its lead over 3; unit 2, made at x2, is left as TD made it
    gamma = 0.95 if reward_mode == "discounted" else 1.0  # the average-reward target has no γ (3.3)
    alpha, lam = 0.05, 0.5
    runs = {}
    for yields in (False, True):
        learner = _learner(reward_mode, yields, receptive_field=0.1, trace_decay=lam)
        learner.start(np.array([0.2, 0.2]))
        learner.step(0.0, np.array([0.6, 0.2]))
        learner.step(-3.0, np.array([0.2, 0.6]), failure=True)
        runs[yields] = learner.itpm.q_values.copy()
    delta1 = gamma * 3.3 - 3.3
    q1 = 3.3 + alpha * delta1  # Q(0, R) = Q(1, R) after step 1
    delta2 = -3.0 + gamma * 3.3 - q1
    trace0 = lam * 0.95  # e(0, R) after step 2's decay
    td = [q1 + alpha * delta2 * trace0, q1 + alpha * delta2, 3.3 + alpha * delta2]
    np.testing.assert_allclose(runs[False][:, R], td)
    closed = [td[0] - trace0 * (td[0] - 3.0), 3.0, td[2]]
    np.testing.assert_allclose(runs[True][:, R], closed)
    np.testing.assert_array_equal(runs[True][:, :R], runs[False][:, :R])  # the fixed actions: TD's alone


def test_a_unit_whose_r_is_under_its_best_fixed_action_is_left_alone():
    # α = 0.5: the failure's TD update alone takes Q(0, R) = 3.3 + 0.5 δ below 3, so the closing changes
    # nothing and the two learners agree exactly
    runs = []
    for yields in (False, True):
        learner = _learner("discounted", yields, learning_rate=0.5)
        learner.start(np.array([0.2, 0.2]))
        learner.step(-3.0, np.array([0.25, 0.2]), failure=True)
        runs.append(learner.itpm.q_values.copy())
    assert runs[0][0, R] < 3.0
    np.testing.assert_array_equal(runs[0], runs[1])


def test_without_a_failure_nothing_closes():
    runs = []
    for yields in (False, True):
        learner = _learner("discounted", yields, receptive_field=0.1)
        learner.start(np.array([0.2, 0.2]))
        for x in ((0.6, 0.2), (0.2, 0.6), (0.6, 0.6)):
            learner.step(-3.0, np.array(x))
        runs.append(learner.itpm.q_values.copy())
    np.testing.assert_array_equal(runs[0], runs[1])
