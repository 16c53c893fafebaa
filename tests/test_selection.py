"""Action selection (sb3_cq.learners.selection): sections 3.1 (ε-greedy) and 3.2 (the continuous blend), by
hand."""

import numpy as np
import pytest

from sb3_cq.learners.selection import (
    blended_action,
    blended_q,
    continuous_selection,
    discrete_selection,
    greedy_index,
)

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]  # [deg] the paper's M = 5 actions
WORKED = [1.0, 2.0, 3.0, 2.5, 0.0]  # docs/algorithm.md's worked example: l = 2, d = 1 and 0.5


# ---------------------------------------------------------------- section 3.2
def test_continuous_action_worked_example():
    q = [1.0, 2.0, 3.0, 2.5, 0.0]
    best, right, left = continuous_selection(q)
    assert best == 2
    assert left == pytest.approx(1 / 3) and right == pytest.approx(1 / 2.25)
    assert blended_action(STEER, best, right, left) == pytest.approx(15 / 2.25 - 5.0)  # 1.6667 [deg]
    assert blended_q(q, best, right, left) == pytest.approx(2.6875)


@pytest.mark.parametrize(
    ("q", "best", "action"),
    [([3.0, 1.0, 0.0, 0.0, 0.0], 0, -30.0 + 15.0 / 6.0), ([0.0, 0.0, 0.0, 1.0, 3.0], 4, 30.0 - 15.0 / 6.0)],
)
def test_continuous_action_at_both_ends_of_the_range(q, best, action):
    b, right, left = continuous_selection(q)
    assert b == best
    assert (right, left) == ((1 / 6, 0.0) if best == 0 else (0.0, 1 / 6))  # the missing neighbour: 0
    assert blended_action(STEER, b, right, left) == pytest.approx(action)
    assert blended_q(q, b, right, left) == pytest.approx((3 + 1 / 6) / (1 + 1 / 6))


def test_continuous_action_stays_within_half_a_step_and_ties_go_low():
    rng = np.random.default_rng(0)
    for q in rng.normal(size=(200, 5)).tolist():
        b, right, left = continuous_selection(q)
        assert abs(blended_action(STEER, b, right, left) - STEER[b]) <= 7.5 + 1e-12
    assert continuous_selection([2.0, 2.0, 1.0])[0] == 0


def test_the_default_blend_scale_is_the_papers():
    # κ = 1 is the paper's 1 / (2 + d²), to the bit
    assert continuous_selection(WORKED) == continuous_selection(WORKED, 1.0) == (2, 1 / 2.25, 1 / 3)


def test_half_blend_scale_halves_both_weights_on_the_worked_example():
    # κ / (2 + d²) with κ = 1/2: right = 0.5 / 2.25 = 2/9 (d = 0.5), left = 0.5 / 3 = 1/6 (d = 1)
    best, right, left = continuous_selection(WORKED, 0.5)
    assert best == 2 and right == pytest.approx(2 / 9) and left == pytest.approx(1 / 6)
    # a = 0 + (2/9) 15 − (1/6) 15 = 10/3 − 5/2 = 5/6 [deg], half of κ = 1's 15/2.25 − 5
    assert blended_action(STEER, best, right, left) == pytest.approx(5 / 6)
    # Q = (3 + (2/9) 2.5 + (1/6) 2) / (1 + 2/9 + 1/6) = (35/9) / (25/18) = 2.8
    assert blended_q(WORKED, best, right, left) == pytest.approx(2.8)


def test_zero_blend_scale_is_the_discrete_action():
    best, right, left = continuous_selection(WORKED, 0.0)
    assert (best, right, left) == (2, 0.0, 0.0)
    assert blended_action(STEER, best, right, left) == STEER[2]
    assert blended_q(WORKED, best, right, left) == 3.0  # Q(i, l) itself


def test_blend_scale_at_the_end_of_the_range_leaves_the_missing_weight_zero():
    # l = 0, d = Q(0) − Q(1) = 2: right = κ / 6 = 1/24 for κ = 1/4, left = 0 (no a_{−1})
    best, right, left = continuous_selection([3.0, 1.0, 0.0, 0.0, 0.0], 0.25)
    assert (best, left) == (0, 0.0) and right == pytest.approx(1 / 24)
    assert blended_action(STEER, best, right, left) == pytest.approx(-30.0 + 15.0 / 24)


# ---------------------------------------------------------------- section 3.1
def test_discrete_selection_greedy_and_exploring():
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    assert discrete_selection([0.0, 5.0, 1.0], 0.0, rng) == (1, True)
    assert rng.bit_generator.state == state  # ε = 0 draws nothing
    picks = [discrete_selection([0.0, 5.0, 1.0], 1.0, rng) for _ in range(300)]
    assert {a for a, _ in picks} == {0, 1, 2}
    assert all(greedy == (a == 1) for a, greedy in picks)


def test_an_exploring_pick_of_a_tied_maximum_counts_as_greedy():
    # greedy means Q(i, a) = max_ϱ Q(i, ϱ) (3.3), not a = argmax: index 1 ties with the argmax 0
    rng = np.random.default_rng(1)
    picks = [discrete_selection([5.0, 5.0, 1.0], 1.0, rng) for _ in range(200)]
    assert {a for a, _ in picks} == {0, 1, 2}
    assert all(greedy == (a in (0, 1)) for a, greedy in picks)


@pytest.mark.parametrize(
    ("q", "index"),
    [
        ([0.0, 5.0, 1.0], 1),
        ([-3.0, -1.0, -2.0], 1),  # all negative
        ([2.0, 2.0, 1.0], 0),  # a tie goes to the lowest index
        ([1.0, 3.0, 3.0, 3.0], 1),
        ([7.0], 0),  # M = 1
    ],
)
def test_greedy_index_is_the_argmax_with_ties_low(q, index):
    assert greedy_index(q) == index
    got = greedy_index(np.array(q))  # a numpy row as well as a list
    assert got == index and type(got) is int
