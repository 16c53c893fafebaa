"""The limits of a map and the check of a saved map state (section 2's ITPM, as ``sb3_cq.map.itpm`` holds it).

A model file names a map's size; these limits keep loading from allocating far more than the file holds (the
adjacency array is units x largest degree): ``check_map_state`` refuses a state beyond them, and learning
never builds one (``ITPM.is_full``, ``ITPM.add_edge``), so that whatever learn() builds, save() writes and
load() reads. The limits are read at call time as this module's globals (``limits.MAX_UNITS``), so
that a test or a user may lower them for one map with ``monkeypatch.setattr(sb3_cq.map.limits, ...)``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from sb3_cq.map.kernels import MAX_ABS_VALUE, MapArrays

INITIAL_DEGREE_CAPACITY = 16  # columns of the adjacency array (doubled when a unit's degree reaches it)
# Limits on a map, so that a model file cannot make loading allocate far more than it holds (the adjacency
# array is units x largest degree): ``set_state`` refuses a map beyond them, and learning never builds one
# (``ITPM.is_full``, ``ITPM.add_edge``), so that whatever learn() builds, save() writes and load() reads.
MAX_UNITS = 2**22  # units in a map (the paper's maps hold hundreds)
MAX_DEGREE = 1024  # neighbours of one unit (the paper reports about 5 on average)
# [bytes] a restored map's adjacency array (capacity x widest row, int64) may take at most the larger of
# this and MAX_ADJACENCY_FACTOR times the bytes of the map's own arrays (positions, Q-values, traces, edges)
MAX_ADJACENCY_BYTES = 64 * 2**20
MAX_ADJACENCY_FACTOR = 8


def capacity_for(n: int) -> int:
    """The arrays' capacity for a restored map of n units (a power of two, at least 64)."""
    # the arrays' capacity for a restored map of n units (a power of two, at least 64)
    return max(64, 1 << max(0, (n - 1).bit_length()))


def width_for(degree: int) -> int:
    # the adjacency array's width for a largest degree: the initial width doubled until it holds it
    width = INITIAL_DEGREE_CAPACITY
    while width < degree:
        width *= 2
    return width


def adjacency_fits(n_units: int, width: int, own_bytes: int) -> bool:
    """Whether a map of ``n_units`` units whose adjacency array is ``width`` wide may be restored: the array
    (capacity x width, int64) takes at most the larger of MAX_ADJACENCY_BYTES and MAX_ADJACENCY_FACTOR times
    ``own_bytes`` (the map's positions, Q-values, traces and edges). ``set_state`` refuses a map that does not
    fit, and learning never builds one (``ITPM.is_full``, ``ITPM.add_edge``): what learns, saves and loads.
    """
    return capacity_for(n_units) * width * 8 <= max(MAX_ADJACENCY_BYTES, MAX_ADJACENCY_FACTOR * own_bytes)


def empty_arrays(obs_dim: int, n_actions: int, capacity: int, width: int) -> MapArrays:
    # all-zero arrays for ``capacity`` units of ``width`` neighbours each, no unit, no edge
    return MapArrays(
        positions_t=np.zeros((obs_dim, capacity), dtype=np.float64),
        scratch=np.zeros(capacity, dtype=np.float64),
        sqnorm=np.zeros(capacity, dtype=np.float64),
        neighbors=np.zeros((capacity, width), dtype=np.int64),
        degree=np.zeros(capacity, dtype=np.int64),
        q=np.zeros((capacity, n_actions), dtype=np.float64),
        traces=np.zeros((capacity, n_actions), dtype=np.float64),
        counts=np.zeros(2, dtype=np.int64),
        visits=np.zeros((capacity, n_actions), dtype=np.float64),
    )


class InvalidMapStateError(ValueError):
    """A map or learner state given to ``set_state`` is inconsistent; the message names the entry."""


class MapState(NamedTuple):
    """A checked map state (``ITPM.check_state``): the arrays of ``get_state``."""

    positions: np.ndarray  # (n, D) float64
    q_values: np.ndarray  # (n, M) float64
    traces: np.ndarray  # (n, M) float64
    edges: np.ndarray  # (E, 2) int64, i < j, in increasing order


def check_map_state(  # noqa: C901  (one check after the other, each with its message)
    state: dict[str, Any], obs_dim: int, n_actions: int
) -> MapState:
    """Check a map state (see ``set_state``) without changing anything.

    Checks the dtypes (float64 positions, Q-values and traces; int64 edges), the shapes ((n, D), (n, M),
    (n, M), (E, 2)), n <= MAX_UNITS, that every value is finite (|positions|, |Q-values| <= MAX_ABS_VALUE,
    traces in [0, 1]), and that the edges are as
    ``get_state`` writes them: i < j < n, each once, in increasing order, no unit with more than
    MAX_DEGREE neighbours.

    :return: the positions, Q-values, traces and edges as arrays (no copies)
    :raises InvalidMapStateError: naming the entry and what was expected
    """
    arrays = []
    for key, dtype, width in (
        ("positions", np.float64, obs_dim),
        ("q_values", np.float64, n_actions),
        ("traces", np.float64, n_actions),
        ("edges", np.int64, 2),
    ):
        value = state.get(key)
        if not isinstance(value, np.ndarray) or value.dtype != dtype or value.ndim != 2:
            got = (
                f"{value.dtype} array of shape {value.shape}"
                if isinstance(value, np.ndarray)
                else (type(value).__name__)
            )
            raise InvalidMapStateError(f"entry {key!r}: expected a 2-D {np.dtype(dtype)} array, got {got}")
        if value.shape[1] != width:
            raise InvalidMapStateError(
                f"entry {key!r}: expected shape (n, {width}), got {value.shape}: the state does not fit"
                f" this map (D = {obs_dim}, M = {n_actions})"
            )
        arrays.append(value)
    pos, q, e, edges = arrays
    n = len(pos)
    if n > MAX_UNITS:
        raise InvalidMapStateError(
            f"entry 'positions': {n:,} units, more than sb3_cq.map.limits.MAX_UNITS = {MAX_UNITS:,}"
        )
    for key, value in (("q_values", q), ("traces", e)):
        if len(value) != n:
            raise InvalidMapStateError(f"entry {key!r}: {len(value)} rows, expected one per unit ({n})")
    for key, value in (("positions", pos), ("q_values", q), ("traces", e)):
        if not np.isfinite(value).all():
            raise InvalidMapStateError(f"entry {key!r} holds NaN or inf: expected finite values")
    for key, value in (("positions", pos), ("q_values", q)):
        if len(value) and np.abs(value).max() > MAX_ABS_VALUE:
            raise InvalidMapStateError(
                f"entry {key!r} holds values beyond ±{MAX_ABS_VALUE:g} (sb3_cq.map.limits.MAX_ABS_VALUE):"
                " expected values whose squares stay finite"
            )
    if len(e) and not ((e >= 0.0) & (e <= 1.0)).all():
        raise InvalidMapStateError("entry 'traces': expected replacing traces in [0, 1]")
    if len(edges):
        if edges.min() < 0 or edges.max() >= n or not (edges[:, 0] < edges[:, 1]).all():
            raise InvalidMapStateError(
                f"entry 'edges': expected pairs (i, j) with 0 <= i < j < {n} (the number of units):"
                " an edge names a missing unit, is a self-loop or is reversed"
            )
        codes = edges[:, 0] * n + edges[:, 1]
        if len(edges) > 1 and not (codes[1:] > codes[:-1]).all():
            raise InvalidMapStateError(
                "entry 'edges': expected each edge once, in increasing order (as get_state writes them)"
            )
        degree = int(np.bincount(edges.ravel(), minlength=n).max())
        if degree > MAX_DEGREE:
            raise InvalidMapStateError(
                f"entry 'edges': a unit has {degree} neighbours, more than"
                f" sb3_cq.map.limits.MAX_DEGREE = {MAX_DEGREE}"
            )
        width = width_for(degree)
        adjacency = capacity_for(n) * width * 8
        own = pos.nbytes + q.nbytes + e.nbytes + edges.nbytes
        if not adjacency_fits(n, width, own):
            raise InvalidMapStateError(
                f"entry 'edges': a unit with {degree} neighbours among {n:,} units needs a"
                f" {adjacency:,}-byte adjacency array, more than sb3_cq.map.limits.MAX_ADJACENCY_FACTOR ="
                f" {MAX_ADJACENCY_FACTOR} times the map's own {own:,} bytes (or MAX_ADJACENCY_BYTES ="
                f" {MAX_ADJACENCY_BYTES:,})"
            )
    return MapState(pos, q, e, edges)
