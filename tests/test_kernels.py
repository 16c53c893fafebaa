"""The compiled kernels of sb3_cq.map.kernels on hand-built map arrays, each against a hand computation."""

import math

import numpy as np
import pytest

from sb3_cq.map.kernels import (
    COUNT_EDGES,
    COUNT_UNITS,
    EDGE_ADDED,
    EDGE_ROW_FULL,
    EDGE_UNCHANGED,
    STEP_DONE,
    STEP_GROW_DEGREE,
    STEP_NEEDS_GENERAL_PATH,
    MapArrays,
    MapRules,
    Pair,
    TDRule,
    add_edge_kernel,
    blend_action_kernel,
    blend_q_kernel,
    inside_step_kernel,
    move_kernel,
    needs_new_unit,
    prune_kernel,
    select_kernel,
    trace_td_kernel,
)

STEER = np.array([-30.0, -15.0, 0.0, 15.0, 30.0])  # [deg] the paper's M = 5 actions


def arrays(positions, q, width=4) -> MapArrays:
    """Map arrays holding the given units (rows of positions and q), no edge, room for two more units."""
    positions, q = np.asarray(positions, dtype=np.float64), np.asarray(q, dtype=np.float64)
    n, capacity = len(positions), len(positions) + 2
    m = MapArrays(
        positions_t=np.zeros((positions.shape[1], capacity)),
        scratch=np.zeros(capacity),
        sqnorm=np.zeros(capacity),
        neighbors=np.zeros((capacity, width), dtype=np.int64),
        degree=np.zeros(capacity, dtype=np.int64),
        q=np.zeros((capacity, q.shape[1])),
        traces=np.zeros((capacity, q.shape[1])),
        counts=np.array([n, 0], dtype=np.int64),
        visits=np.zeros((capacity, q.shape[1])),
    )
    m.positions_t[:, :n] = positions.T
    m.sqnorm[:n] = (positions**2).sum(axis=1)
    m.q[:n] = q
    return m


def test_the_named_structures_keep_their_field_order():
    # the kernels rename plain tuples by position (MapArrays(*arrays)): the field order is the contract
    assert MapArrays._fields == (
        "positions_t", "scratch", "sqnorm", "neighbors", "degree", "q", "traces", "counts", "visits",
    )  # fmt: skip
    assert Pair._fields == ("unit", "best", "right", "left")
    assert MapRules._fields == ("receptive_field", "nearest_rate", "neighbor_rate")
    assert TDRule._fields == (
        "decay", "gamma", "average", "continuous", "actions", "blend_scale", "exploration_bonus",
    )  # fmt: skip
    assert (COUNT_UNITS, COUNT_EDGES) == (0, 1)


@pytest.mark.parametrize(
    ("nearest", "distance", "failure", "expected"),
    [
        (-1, math.inf, False, True),  # an empty map (or every distance NaN)
        (0, 0.25, False, True),  # outside k_r = 0.2
        (0, 0.2, False, False),  # on the border: inside (‖x' − w_b'‖ > k_r inserts)
        (0, 0.1, True, True),  # a failure state always inserts
        (3, math.nan, False, True),  # a NaN distance is not inside
    ],
)
def test_needs_new_unit_is_step_4(nearest, distance, failure, expected):
    assert needs_new_unit(nearest, distance, 0.2, failure) is expected


def test_blends_of_section_3_2_on_the_worked_example():
    # docs/algorithm.md: Q = [1, 2, 3, 2.5, 0], l = 2, left = 1/3, right = 1/2.25
    q = np.array([[9.0, 9.0, 9.0, 9.0, 9.0], [1.0, 2.0, 3.0, 2.5, 0.0]])
    pair, q_value = select_kernel(q, 1, True, 1.0)
    unit, best, right, left = pair
    assert (unit, best) == (1, 2)
    assert left == pytest.approx(1 / 3) and right == pytest.approx(1 / 2.25)
    assert q_value == pytest.approx(2.6875) == blend_q_kernel(q, pair)
    assert blend_action_kernel(STEER, pair) == pytest.approx(15 / 2.25 - 5.0)  # 1.6667 [deg]
    # discrete: the greedy action, no blend, Q(i, l) itself
    assert select_kernel(q, 1, False, 1.0) == ((1, 2, 0.0, 0.0), 3.0)
    assert blend_action_kernel(STEER, (1, 2, 0.0, 0.0)) == 0.0


@pytest.mark.parametrize("scale", [0.0, 0.25, 1.0])
def test_the_blend_scale_multiplies_both_weights(scale):
    # κ / (2 + d²): on the worked example left = κ/3, right = κ/2.25, a = κ (15/2.25 − 5)
    q = np.array([[1.0, 2.0, 3.0, 2.5, 0.0]])
    (_, best, right, left), q_value = select_kernel(q, 0, True, scale)
    assert best == 2 and left == pytest.approx(scale / 3) and right == pytest.approx(scale / 2.25)
    assert blend_action_kernel(STEER, (0, best, right, left)) == pytest.approx(scale * (15 / 2.25 - 5.0))
    assert q_value == pytest.approx((3.0 + right * 2.5 + left * 2.0) / (1 + right + left))
    if scale == 1.0:  # the paper's weights, to the bit
        assert (right, left) == (1.0 / (2.0 + 0.25), 1.0 / (2.0 + 1.0))


def test_add_edge_counts_and_refuses_a_full_row():
    m = arrays(np.zeros((3, 1)), np.zeros((3, 2)), width=1)
    assert add_edge_kernel(tuple(m), 0, 0) == EDGE_UNCHANGED  # no self-loop
    assert add_edge_kernel(tuple(m), 0, 1) == EDGE_ADDED
    assert add_edge_kernel(tuple(m), 1, 0) == EDGE_UNCHANGED  # the edge exists
    assert m.counts[COUNT_EDGES] == 1 and m.degree[:3].tolist() == [1, 1, 0]
    assert add_edge_kernel(tuple(m), 0, 2) == EDGE_ROW_FULL  # row 0 holds one neighbour: nothing changes
    assert m.counts[COUNT_EDGES] == 1 and m.degree[:3].tolist() == [1, 1, 0]


def test_move_is_rule_2_on_the_nearest_unit_and_its_neighbours():
    m = arrays([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]], np.zeros((3, 2)))
    add_edge_kernel(tuple(m), 0, 1)
    move_kernel(tuple(m), (0.2, 0.5, 0.25), 0, np.array([2.0, 2.0]))  # δ = 0.5, δ_r = 0.25
    w = m.positions_t.T
    np.testing.assert_allclose(w[0], [1.0, 1.0])  # w + δ (x' − w)
    np.testing.assert_allclose(w[1], [1.25, 0.5])  # a neighbour: w + δ_r (x' − w)
    np.testing.assert_allclose(w[2], [0.0, 2.0])  # not a neighbour: unchanged
    np.testing.assert_allclose(m.sqnorm[:3], (w[:3] ** 2).sum(axis=1))


@pytest.mark.parametrize("continuous", [True, False])
def test_trace_td_update_is_6_1_and_6_2(continuous):
    q0 = [[1.0, 2.0, 3.0, 2.5, 0.0], [0.0, 0.0, 3.0, 0.0, 0.0]]
    m = arrays(np.zeros((2, 1)), q0)
    m.traces[1, 2] = 0.5  # unit 1 was active before this step
    pair, q_sa = select_kernel(m.q, 0, continuous, 1.0)
    active = np.array([1, 0], dtype=np.int64)
    decay, alpha, target = 0.7 * 0.95, 0.1, 1.0
    delta = trace_td_kernel(tuple(m), active, 1, 2, pair, decay, alpha, target)
    assert delta == pytest.approx(target - q_sa)  # δ = target − Q(i, a)
    _, best, right, left = pair
    expected_e0 = np.zeros(5)
    norm = 1 + right + left
    expected_e0[best] = 1 / norm  # 1 in discrete mode (right = left = 0)
    if continuous:
        expected_e0[best + 1], expected_e0[best - 1] = right / norm, left / norm
    np.testing.assert_allclose(m.traces[0], expected_e0)
    assert m.traces[1, 2] == pytest.approx(0.5 * decay)  # × λγ, not replaced
    np.testing.assert_allclose(m.q[0], np.array(q0[0]) + alpha * delta * expected_e0)  # ΔQ = α δ e
    assert m.q[1, 2] == pytest.approx(3.0 + alpha * delta * 0.5 * decay)


def test_prune_drops_units_whose_traces_are_under_the_cutoff():
    e = np.array([[1e-12, 0.0], [0.3, 1e-12], [np.nan, 0.0], [0.0, 1e-11]])
    active = np.array([0, 1, 2, 3], dtype=np.int64)
    assert prune_kernel(e, active, 4, 1e-10) == 2
    assert active[:2].tolist() == [1, 2]  # the kept ones, in order (a NaN trace keeps its unit)
    assert not e[0].any() and not e[3].any()


def _step(m, pair, x, reward=0.1, continuous=True, average=False, bonus=0.0):
    td = (0.7 * 0.95, 0.95, average, continuous, STEER, 1.0, bonus)
    active = np.array([pair[0]], dtype=np.int64)
    return inside_step_kernel(tuple(m), (0.2, 0.05, 0.005), td, pair, x, active, 1, reward, 0.1, 0.0)


def test_inside_step_does_the_whole_common_step():
    m = arrays([[0.0, 0.0], [0.5, 0.0]], [[1.0, 2.0, 3.0, 2.5, 0.0], [0.0, 0.0, 3.0, 0.0, 0.0]])
    pair, q_sa = select_kernel(m.q, 0, True, 1.0)
    x = np.array([0.1, 0.0])  # inside unit 0's receptive field
    expected_next, q_next = select_kernel(m.q.copy(), 0, True, 1.0)
    status, next_pair, (delta, action) = _step(m, pair, x)
    assert status == STEP_DONE and next_pair == expected_next
    assert delta == pytest.approx(0.1 + 0.95 * q_next - q_sa)  # δ = z + γ Q(i', a') − Q(i, a)
    assert action == pytest.approx(blend_action_kernel(STEER, next_pair))
    assert m.counts[COUNT_EDGES] == 1 and m.neighbors[0, 0] == 1  # rule 1D: b'–b''
    np.testing.assert_allclose(m.positions_t.T[0], [0.005, 0.0])  # rule 2: δ = 0.05
    np.testing.assert_allclose(m.positions_t.T[1], [0.5 - 0.005 * 0.4, 0.0])  # δ_r = 0.005


def test_inside_step_changes_nothing_when_a_unit_is_needed_or_a_row_is_full():
    m = arrays([[0.0, 0.0], [0.5, 0.0]], np.ones((2, 5)))
    before = m._replace(scratch=None)._asdict()
    before = {name: value.copy() for name, value in before.items() if value is not None}
    status, pair, _ = _step(m, (0, 2, 0.0, 0.0), np.array([3.0, 3.0]))  # outside every field
    assert status == STEP_NEEDS_GENERAL_PATH and pair[0] == 1  # b' is reported
    full = arrays([[0.0, 0.0], [0.5, 0.0]], np.ones((2, 5)), width=1)
    full.degree[0], full.neighbors[0, 0] = 1, 1  # the edge 0-1 exists: 1D adds nothing
    full.degree[1], full.neighbors[1, 0] = 1, 0
    assert _step(full, (0, 2, 0.0, 0.0), np.array([0.1, 0.0]))[0] == STEP_DONE
    crowded = arrays([[0.0, 0.0], [0.5, 0.0], [0.0, 0.5]], np.ones((3, 5)), width=1)
    crowded.degree[0], crowded.neighbors[0, 0] = 1, 2  # row 0 is full and 0-1 is missing
    assert _step(crowded, (0, 2, 0.0, 0.0), np.array([0.1, 0.0]))[0] == STEP_GROW_DEGREE
    # the search's scratch row aside, nothing changed
    assert all(np.array_equal(getattr(m, name), value) for name, value in before.items())
    assert crowded.counts[COUNT_EDGES] == 0 and crowded.degree[:3].tolist() == [1, 0, 0]
    assert _step(arrays(np.zeros((0, 2)), np.zeros((0, 5))), (0, 2, 0.0, 0.0), np.zeros(2))[0] == (
        STEP_NEEDS_GENERAL_PATH
    )  # an empty map
