"""The ITPM of section 2: nearest units, insertion, the self-organising rules 1A-1D and 2, state I/O."""

import numpy as np
import pytest
from table1 import map_kwargs

from sb3_cq.map.itpm import ITPM


def make_map(points, **kwargs):
    itpm = ITPM(obs_dim=2, n_actions=3, initial_capacity=2, **map_kwargs(**kwargs))
    for p in points:
        itpm.add_unit(np.asarray(p, dtype=float), np.zeros(3), np.zeros(3))
    return itpm


def test_empty_map_has_no_nearest_unit():
    itpm = make_map([])
    assert itpm.nearest(np.zeros(2)) == (-1, float("inf"))
    assert itpm.nearest_two(np.zeros(2)) == (-1, float("inf"), -1)
    assert itpm.mean_degree == 0.0


def test_nearest_and_second_nearest_are_euclidean():
    itpm = make_map([[0.0, 0.0], [1.0, 0.0], [0.0, 0.3]])
    b1, d1, b2 = itpm.nearest_two(np.array([0.1, 0.2]))
    assert (b1, b2) == (2, 0)
    assert d1 == pytest.approx(np.hypot(0.1, 0.1))
    idx, dist = itpm.nearest_batch(np.array([[0.9, 0.0], [0.0, 0.29]]))
    assert idx.tolist() == [1, 2]
    np.testing.assert_allclose(dist, [0.1, 0.01])


def test_one_unit_map_has_b1_equal_b2_and_no_self_loop():
    itpm = make_map([[0.0, 0.0]])
    b1, _, b2 = itpm.nearest_two(np.array([0.05, 0.0]))
    assert b1 == b2 == 0
    itpm.self_organize(np.array([0.05, 0.0]), b1, b2, new_unit=-1)  # rule 1D with b' = b''
    assert itpm.n_edges == 0 and itpm.neighbors(0) == []


def test_rule_1d_connects_nearest_and_second_nearest():
    itpm = make_map([[0.0, 0.0], [0.4, 0.0], [2.0, 2.0]])
    x = np.array([0.1, 0.0])
    b1, _, b2 = itpm.nearest_two(x)
    assert itpm.self_organize(x, b1, b2, new_unit=-1) == 0
    assert itpm.edges == {(0, 1)}


def test_rules_1a_1b_1c_and_rule_2_after_insertion():
    itpm = make_map([[0.0, 0.0], [0.4, 0.0]], nearest_lr=0.05, neighbor_lr=0.005)
    itpm.add_edge(0, 1)
    x = np.array([0.2, 0.5])
    b1, _, b2 = itpm.nearest_two(x)
    u = itpm.add_unit(x, np.zeros(3), np.zeros(3))
    assert itpm.self_organize(x, b1, b2, new_unit=u) == u  # 1C: b' ← u
    assert itpm.edges == {(0, 2), (1, 2)}  # 1A creates u–b', u–b''; 1B removes b'–b''
    # rule 2: b' = u sits on x' (no move); its neighbours move by δ_r (x' − w_r)
    np.testing.assert_allclose(itpm.positions[2], x)
    np.testing.assert_allclose(itpm.positions[0], [0.005 * 0.2, 0.005 * 0.5])
    np.testing.assert_allclose(itpm.positions[1], [0.4 + 0.005 * (0.2 - 0.4), 0.005 * 0.5])


def test_rule_2_moves_nearest_by_delta_and_neighbours_by_delta_r():
    itpm = make_map([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]], nearest_lr=0.05, neighbor_lr=0.005)
    itpm.add_edge(0, 1)
    itpm.add_edge(0, 2)
    x = np.array([0.1, 0.1])
    itpm.self_organize(x, 0, 1, new_unit=-1)
    np.testing.assert_allclose(itpm.positions[0], [0.005, 0.005])  # δ = 0.05
    np.testing.assert_allclose(itpm.positions[1], [1.0 + 0.005 * (0.1 - 1.0), 0.0005])  # δ_r = 0.005
    np.testing.assert_allclose(itpm.positions[2], [0.0005, 1.0 + 0.005 * (0.1 - 1.0)])
    np.testing.assert_allclose(itpm.positions[3], [5.0, 5.0])  # not a neighbour: does not move
    # the cached squared norms follow the moves: distances stay exact
    assert itpm.nearest(np.array([1.0, 0.0]))[1] == pytest.approx(
        np.hypot(1.0 - itpm.positions[1, 0], 0.0005)
    )


def test_arrays_grow_by_doubling_and_keep_their_content():
    rng = np.random.default_rng(0)
    pts = rng.random((37, 2))
    itpm = make_map(pts)
    assert itpm.n_units == 37 and len(itpm._pos) == 64
    np.testing.assert_array_equal(itpm.positions, pts)


def test_max_units_refuses_insertion():
    itpm = make_map([[0.0, 0.0]], max_units=1)
    assert itpm.is_full
    with pytest.raises(RuntimeError, match="max_units=1"):
        itpm.add_unit(np.ones(2), np.zeros(3), np.zeros(3))


def test_state_round_trip_is_exact():
    rng = np.random.default_rng(1)
    itpm = make_map(rng.random((9, 2)))
    itpm.arrays.q[:9] = rng.random((9, 3))
    itpm.arrays.traces[:9] = rng.random((9, 3))
    for i, j in [(0, 1), (1, 2), (3, 8), (4, 8)]:
        itpm.add_edge(i, j)
    other = ITPM(obs_dim=2, n_actions=3, **map_kwargs())
    other.set_state(itpm.get_state())
    assert other.edges == itpm.edges
    for name in ("positions", "q_values", "traces"):
        np.testing.assert_array_equal(getattr(other, name), getattr(itpm, name))
    x = rng.random(2)
    assert other.nearest_two(x) == itpm.nearest_two(x)


@pytest.mark.parametrize(
    ("edges", "match"), [([[0, 5]], "missing unit"), ([[1, 1]], "self-loop"), ([[-1, 0]], "missing unit")]
)
def test_set_state_rejects_bad_edges(edges, match):
    itpm = make_map([[0.0, 0.0], [1.0, 1.0]])
    state = itpm.get_state()
    state["edges"] = np.array(edges)
    with pytest.raises(ValueError, match=match):
        ITPM(2, 3, **map_kwargs()).set_state(state)


def test_set_state_rejects_wrong_dimensions():
    state = make_map([[0.0, 0.0]]).get_state()
    with pytest.raises(ValueError, match="does not fit"):
        ITPM(3, 3, **map_kwargs()).set_state(state)


def test_restored_adjacency_is_the_one_add_edge_builds():
    """set_state builds the adjacency rows at once, exactly as add_edge() edge after edge would."""
    rng = np.random.default_rng(5)
    source = ITPM(3, 2, **map_kwargs())
    for _ in range(300):
        source.add_unit(rng.random(3), np.zeros(2), np.zeros(2))
    for _ in range(3000):  # hubs wider than the initial 16 columns, and removals (rows out of order)
        i, j = (
            (int(v) for v in rng.integers(0, 300, 2) ** 2 // 300)
            if rng.random() < 0.5
            else rng.integers(0, 300, 2)
        )
        source.add_edge(int(i), int(j))
        if rng.random() < 0.2:
            source.remove_edge(int(j), int(i))
    state = source.get_state()
    restored = ITPM(3, 2, **map_kwargs())
    restored.set_state(state)
    reference = ITPM(3, 2, **map_kwargs())
    for _ in range(300):
        reference.add_unit(np.zeros(3), np.zeros(2), np.zeros(2))
    for i, j in state["edges"].tolist():
        reference.add_edge(i, j)
    n = reference.n_units
    assert restored.arrays.neighbors.shape[1] == reference.arrays.neighbors.shape[1] > 16
    np.testing.assert_array_equal(restored.arrays.degree[:n], reference.arrays.degree[:n])
    np.testing.assert_array_equal(restored.arrays.neighbors[:n], reference.arrays.neighbors[:n])
    assert restored.n_edges == reference.n_edges == len(state["edges"])
