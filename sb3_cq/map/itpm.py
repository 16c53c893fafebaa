"""The incremental topology preserving map (ITPM) of Millán, Posenato & Dedieu (2002), section 2.

numpy and numba only: no SB3, no torch. The map holds units (a position in observation space, M Q-values and M
eligibility traces each) and undirected edges between them. It knows how to find the nearest units,
insert a unit and apply the self-organising rules 1A-1D and 2 of section 2.2. Which units are inserted
and what their Q-values are is decided by the learner (`sb3_cq.learners.td`), which owns the TD rules.

Units are never removed (section 2.2). Arrays grow by doubling, so inserting is amortised O(1). The edges
are held as a padded adjacency array (row i: the neighbours of unit i, in no particular order, then
padding; ``_deg[i]`` of them), whose width doubles when a unit's degree reaches it. The map owns its arrays:
it runs the compiled kernels of ``sb3_cq.map.kernels`` on them (the nearest-unit search, rule 2's moves, and
for the learner the TD update, the trace pruning and ``step_inside``, one whole common learning step in
one compiled call), and no other module touches them. Everything else is numpy and Python.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator
from typing import Any, NamedTuple

import numba
import numpy as np

from sb3_cq.map import limits
from sb3_cq.map.kernels import (
    COUNT_EDGES,
    COUNT_UNITS,
    EDGE_ROW_FULL,
    STEP_DONE,
    STEP_GROW_DEGREE,
    STEP_NEEDS_GENERAL_PATH,
    MapArrays,
    MapRules,
    Pair,
    TDRule,
    add_edge_kernel,
    inside_step_kernel,
    move_kernel,
    nearest_two_kernel,
    neighborhood_kernel,
    prune_kernel,
    smooth_step_kernel,
    smoothed_select_kernel,
    smoothed_td_kernel,
    trace_td_kernel,
)
from sb3_cq.map.limits import MAX_ABS_VALUE, InvalidMapStateError, MapState, check_map_state

__all__ = [
    "ITPM",
    "MAX_ABS_VALUE",
    "STEP_DONE",
    "STEP_NEEDS_GENERAL_PATH",
    "InsideStep",
    "InvalidMapStateError",
    "MapArrays",
    "MapState",
    "Pair",
]


#: ``inside_step_kernel`` compiled once per dtype of x' (native float32, float64; see ``_typed_inside_step``),
#: keyed by the dtype itself: a byte-swapped float32 hashes apart, so it never reaches a native entry
_INSIDE_STEP_ENTRIES: dict[np.dtype, Callable[..., Any]] = {}
_PAIR_TYPE = numba.typeof((0, 0, 0.0, 0.0))  # Pair as the kernel takes it: unit, best (int64), right, left
_NUMBERS = (numba.int64, numba.float64, numba.float64, numba.float64)  # n_active, z, α, ρ


def _typed_inside_step(args: tuple) -> Callable[..., Any]:
    """``inside_step_kernel`` for the arguments ``args`` of ``ITPM.step_inside``, typed once, not per call.

    numba's dispatcher types every argument at each call, and a tuple of arrays (the map's ``MapArrays``,
    the ``TDRule``) field by field in Python, a cost the typed entry point does not pay (its effect on
    learn() is measured by ``python -m benchmarks.scripts.learn_speed``). Every argument but x'
    has one type whatever the map and the robot: the map's own float64/int64 C arrays, its rules and the
    learner's ``TDRule`` (floats and bools, made so by ``float()``/``bool()`` where they are set), the
    active-unit buffer (int64), the pair (two ints, two floats) and numbers, which the entry point converts as
    the dispatcher would (a float32 reward to float64, exactly). So the kernel is compiled once for each dtype
    of x' that the learner passes as it is (float32 or float64, ``TDLearner._map_input``), from the types of
    the first such call. Any other x' (not a C-contiguous, aligned, writeable 1-D float32/float64 array of
    native byte order) goes through the dispatcher. The results are the dispatcher's, bit for bit
    (``python -m benchmarks.fingerprint``).
    """
    x = args[4]
    if x.ndim != 1 or not x.flags.carray or x.dtype.char not in "fd" or not x.dtype.isnative:
        return inside_step_kernel
    entry = _INSIDE_STEP_ENTRIES.get(x.dtype)
    if entry is None:
        arrays, rules, td, _, _, active = (numba.typeof(value) for value in args[:6])
        signature = (arrays, rules, td, _PAIR_TYPE, numba.typeof(x), active, *_NUMBERS)
        entry = _INSIDE_STEP_ENTRIES[x.dtype] = inside_step_kernel.compile(signature)
    return entry


_tuple_new = tuple.__new__  # a NamedTuple built from a plain tuple of its fields, in C


class InsideStep(NamedTuple):
    """What ``ITPM.step_inside`` did: with status STEP_DONE, the whole learning step; with
    STEP_NEEDS_GENERAL_PATH nothing (x' needs a new unit; ``pair.unit`` is b', -1 when no distance was
    finite) and the learner takes its general path."""

    status: int  # STEP_DONE or STEP_NEEDS_GENERAL_PATH
    pair: Pair  # (i', a'): b', the best discrete action l' there and its blend weights (0 in discrete mode)
    delta: float  # the TD error δ
    action: float  # a', in the units of the actions


class ITPM:
    """
    Incremental topology preserving map (Millán 1997; the paper's section 2).

    A unit i holds a position w_i (the centre of its receptive field), Q-values Q(i, ϱ) and eligibility
    traces e(i, ϱ) for the M discrete actions ϱ = 0 ... M-1. Every receptive field has the same radius
    k_r (the paper's note 2); distances are Euclidean (note 1). Edges are undirected and never join a
    unit to itself. The arrays are one ``sb3_cq.map.kernels.MapArrays``, which the map passes to its kernels.

    :param obs_dim: Dimension D of the observation space (the paper: 16 sensor values).
    :param n_actions: Number M of discrete actions (the paper: 5).
    :param receptive_field: Radius k_r of every unit's receptive field.
    :param nearest_lr: δ, the rate at which the nearest unit moves toward x'.
    :param neighbor_lr: δ_r, the rate at which its neighbours move toward x'.
        (No defaults: the paper's Table 1 is written once, as the defaults of ``sb3_cq.ContinuousActionQ``.)
    :param initial_capacity: Number of units preallocated; the arrays double when full.
    :param max_units: Upper bound on the number of units (None: unbounded). The map itself only
        refuses to grow past it (``is_full``); the learner decides what to do instead.
    """

    def __init__(
        self,
        obs_dim: int,
        n_actions: int,
        *,
        receptive_field: float,
        nearest_lr: float,
        neighbor_lr: float,
        initial_capacity: int = 64,
        max_units: int | None = None,
    ) -> None:
        if obs_dim < 1 or n_actions < 1:
            raise ValueError(f"ITPM needs obs_dim >= 1 and n_actions >= 1, got {obs_dim} and {n_actions}")
        if max_units is not None and max_units < 1:
            raise ValueError(f"max_units must be None or a positive integer, got {max_units}")
        self.obs_dim = int(obs_dim)
        self.n_actions = int(n_actions)
        self.receptive_field = float(receptive_field)  # k_r
        self.nearest_lr = float(nearest_lr)  # δ
        self.neighbor_lr = float(neighbor_lr)  # δ_r
        self.rules = MapRules(self.receptive_field, self.nearest_lr, self.neighbor_lr)
        self._rules = tuple(self.rules)  # the kernels' plain-tuple form (sb3_cq.map.kernels: why)
        self.max_units = None if max_units is None else int(max_units)
        self.degree_limit_warned = False
        capacity = max(1, int(initial_capacity))
        self._use(limits.empty_arrays(self.obs_dim, self.n_actions, capacity, limits.INITIAL_DEGREE_CAPACITY))

    def _use(self, arrays: MapArrays) -> None:
        # make ``arrays`` the map's arrays (and keep the plain tuple the kernels take in step with them)
        self.arrays = arrays
        self._raw = tuple(arrays)

    # ------------------------------------------------------------------ views
    @property
    def _n(self) -> int:
        return int(self.arrays.counts[COUNT_UNITS])

    @property
    def _pos(self) -> np.ndarray:
        # w_i for every allocated unit, shape (capacity, D): a view of the transposed store
        return self.arrays.positions_t.T

    @property
    def n_units(self) -> int:
        """Number of units in the map."""
        return int(self.arrays.counts[COUNT_UNITS])

    @property
    def positions(self) -> np.ndarray:
        """Unit positions w_i, shape (n_units, D) (a view: do not resize)."""
        return self._pos[: self._n]

    @property
    def q_values(self) -> np.ndarray:
        """Q(i, ϱ), shape (n_units, M) (a view)."""
        return self.arrays.q[: self._n]

    @property
    def visits(self) -> np.ndarray:
        """N(i, ϱ), how often each action was selected in each unit, shape (n_units, M) (a view; counted by
        the learner while its exploration bonus is on, else 0; saved with the learner's state)."""
        return self.arrays.visits[: self._n]

    @property
    def traces(self) -> np.ndarray:
        """Eligibility traces e(i, ϱ), shape (n_units, M) (a view)."""
        return self.arrays.traces[: self._n]

    @property
    def n_edges(self) -> int:
        """Number of undirected edges."""
        return int(self.arrays.counts[COUNT_EDGES])

    @property
    def edges(self) -> set[tuple[int, int]]:
        """The undirected edges as a set of (i, j) with i < j."""
        return set(self.iter_edges())

    def iter_edges(self) -> Iterator[tuple[int, int]]:
        """The edges (i, j), i < j, in a deterministic order (by i, then j)."""
        for i in range(self._n):
            for j in self.neighbors(i):
                if i < j:
                    yield i, j

    def neighbor_index(self, i: int) -> np.ndarray:
        """The neighbours of unit i as an int64 array, in increasing order."""
        return np.sort(self.arrays.neighbors[i, : self.arrays.degree[i]])

    def neighbors(self, i: int) -> list[int]:
        """The units joined to unit i by an edge, in increasing order."""
        return sorted(self.arrays.neighbors[i, : self.arrays.degree[i]].tolist())

    @property
    def mean_degree(self) -> float:
        """Mean number of neighbours per unit (the paper reports about 5 at the end of learning)."""
        n = self._n
        return 2.0 * self.n_edges / n if n else 0.0

    @property
    def is_full(self) -> bool:
        """True when the map may take no more units (``full_reason`` says why)."""
        return self.full_reason is not None

    @property
    def full_reason(self) -> str | None:
        """Why the map may take no more units, or None: ``unit_limit`` is reached, or one more unit would make
        its adjacency array more than a model file may hold (``adjacency_fits``, with the map's own bytes
        counted without its edges)."""
        n = self._n
        if self.max_units is not None and n >= self.max_units:
            return f"max_units={self.max_units}"
        if n >= limits.MAX_UNITS:
            return f"sb3_cq.map.limits.MAX_UNITS = {limits.MAX_UNITS:,}, the most units a model file may hold"
        width = self.arrays.neighbors.shape[1]
        if not limits.adjacency_fits(n + 1, width, self._own_bytes(n + 1)):
            return (
                f"its adjacency array ({width} neighbours wide) would take more than a model file may hold"
                f" (sb3_cq.map.limits.MAX_ADJACENCY_FACTOR = {limits.MAX_ADJACENCY_FACTOR} times the map's"
                " own bytes)"
            )
        return None

    def _own_bytes(self, n_units: int) -> int:
        # the bytes of n units' positions, Q-values and traces in a model file (the edges not counted: rule 1B
        # may remove some later)
        return n_units * (self.obs_dim + 2 * self.n_actions) * 8

    # ------------------------------------------------------------ nearest units
    def _sq_distances(self, x: np.ndarray) -> np.ndarray:
        # ‖x − w_i‖² = |w_i|² − 2 w_i·x + |x|² (one matrix-vector product; note 1: Euclidean)
        n = self._n
        return self.arrays.sqnorm[:n] - 2.0 * (np.ascontiguousarray(self._pos[:n]) @ x) + float(x @ x)

    def nearest(self, x: np.ndarray) -> tuple[int, float]:
        """
        The unit nearest to x and its Euclidean distance.

        :param x: An observation, shape (D,).
        :return: (index, distance), or (-1, inf) when the map is empty.
        """
        if self._n == 0:
            return -1, float("inf")
        b = int(np.argmin(self._sq_distances(x)))
        return b, float(np.sqrt(np.sum((self._pos[b] - x) ** 2)))

    def nearest_two(self, x: np.ndarray) -> tuple[int, float, int]:
        """
        b', its distance, and b'' (section 2.2: the nearest and the second nearest unit for x').

        With one unit, b' = b'' (section 2.2); with none, (-1, inf, -1). Ties go to the lower index.
        """
        n = self._n
        if n == 0:
            return -1, float("inf"), -1
        m = self.arrays
        b1, dist, b2 = nearest_two_kernel(m.positions_t, n, np.asarray(x, dtype=np.float64), m.scratch)
        return b1, dist, (b1 if b2 < 0 else b2)

    def nearest_batch(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest unit index and distance for each row of x, shape (n, D); (-1, inf) when empty."""
        n = self._n
        if n == 0:
            return np.full(len(x), -1, dtype=np.int64), np.full(len(x), np.inf)
        pos = np.ascontiguousarray(self._pos[:n])  # the (n, D) layout the products were always computed on
        d2 = self.arrays.sqnorm[:n][None, :] - 2.0 * (x @ pos.T) + np.einsum("ij,ij->i", x, x)[:, None]
        idx = np.argmin(d2, axis=1)
        dist = np.sqrt(np.sum((self._pos[idx] - x) ** 2, axis=1))
        return idx.astype(np.int64), dist

    # --------------------------------------------------------------- mutation
    def _grow(self) -> None:
        # double the number of units the arrays hold (the first n rows copied)
        old, n = self.arrays, self._n
        new = limits.empty_arrays(self.obs_dim, self.n_actions, 2 * len(old.sqnorm), old.neighbors.shape[1])
        new.positions_t[:, :n] = old.positions_t[:, :n]
        for name in ("sqnorm", "neighbors", "degree", "q", "traces", "visits"):
            getattr(new, name)[:n] = getattr(old, name)[:n]
        new.counts[:] = old.counts
        self._use(new)

    def _grow_degree(self) -> bool:
        # double the width of the adjacency array (a unit's degree reached it), unless that would allow more
        # than MAX_DEGREE neighbours or an array that a model file may not hold (adjacency_fits): False then,
        # and the edge that needed the room is not made (warned once)
        old = self.arrays.neighbors
        width = 2 * old.shape[1]
        if width > limits.MAX_DEGREE or not limits.adjacency_fits(self._n, width, self._own_bytes(self._n)):
            if not self.degree_limit_warned:
                self.degree_limit_warned = True
                warnings.warn(
                    f"a unit of the map has {old.shape[1]} neighbours, the most a model file may hold here"
                    f" (sb3_cq.map.limits.MAX_DEGREE = {limits.MAX_DEGREE}, and MAX_ADJACENCY_FACTOR ="
                    f" {limits.MAX_ADJACENCY_FACTOR} times the map's own bytes for its adjacency array):"
                    " rule 1 makes no more edges to it",
                    RuntimeWarning,
                    stacklevel=4,
                )
            return False
        wide = np.zeros((len(old), width), dtype=np.int64)
        wide[:, : old.shape[1]] = old
        self._use(self.arrays._replace(neighbors=wide))
        return True

    def has_edge(self, i: int, j: int) -> bool:
        """True when units i and j are joined by an edge."""
        return j in self.arrays.neighbors[i, : self.arrays.degree[i]].tolist()

    def add_unit(self, x: np.ndarray, q_row: np.ndarray, trace_row: np.ndarray) -> int:
        """
        Insert a unit centred on x (section 2.1: w_u = x'), with the given Q-values and traces.

        :return: The new unit's index.
        :raises RuntimeError: when the map is full (``max_units`` reached).
        """
        reason = self.full_reason
        if reason is not None:
            raise RuntimeError(f"the map is full ({self._n} units): {reason}")
        u = self._n
        if u == len(self.arrays.sqnorm):
            self._grow()
        m = self.arrays
        m.positions_t[:, u] = x
        w = np.ascontiguousarray(m.positions_t[:, u])
        m.sqnorm[u] = float(w @ w)
        m.q[u] = q_row
        m.traces[u] = trace_row
        m.visits[u] = 0.0
        m.degree[u] = 0
        m.counts[COUNT_UNITS] = u + 1
        return u

    def add_edge(self, i: int, j: int) -> None:
        """Join units i and j (nothing happens for i == j or an existing edge, nor when one of them has the
        most neighbours a model file may hold: ``_grow_degree``)."""
        if add_edge_kernel(self._raw, i, j) == EDGE_ROW_FULL and self._grow_degree():
            add_edge_kernel(self._raw, i, j)

    def remove_edge(self, i: int, j: int) -> None:
        """Remove the edge between i and j if it exists."""
        if self.has_edge(i, j):
            m = self.arrays
            for a, b in ((i, j), (j, i)):
                row, k = m.neighbors[a], int(m.degree[a]) - 1
                row[row[: k + 1].tolist().index(b)] = row[k]  # the last neighbour takes b's place
                m.degree[a] = k
            m.counts[COUNT_EDGES] -= 1

    def self_organize(self, x: np.ndarray, b1: int, b2: int, new_unit: int) -> int:
        """
        The self-organising rules of section 2.2 for the situation x' just perceived.

        Rule 1: if a unit u was added (``new_unit >= 0``): (A) create the edges u–b' and u–b'' (when
        they exist), (B) remove the edge b'–b'' if there is one, (C) b' ← u; else (D) create the edge
        b'–b'' if absent (not when b' = b'', i.e. a one-unit map: no self-loops).
        Rule 2: Δw_b' = δ (x' − w_b') and Δw_r = δ_r (x' − w_r) for every neighbour r of b'.

        :param x: The situation x', shape (D,).
        :param b1: b', the nearest unit before any insertion (-1 when the map was empty).
        :param b2: b'', the second nearest unit before any insertion (-1 when the map was empty).
        :param new_unit: The index of the unit u just inserted at x', or -1.
        :return: The unit that classifies x' (u or b').
        """
        if new_unit >= 0:
            if b1 >= 0:
                self.add_edge(new_unit, b1)  # 1A
                self.add_edge(new_unit, b2)  # 1A (the same edge when b' = b'')
                self.remove_edge(b1, b2)  # 1B
            b1 = new_unit  # 1C
        elif b1 >= 0:
            self.add_edge(b1, b2)  # 1D
        else:
            return -1
        # rule 2: Δw_b' = δ (x' − w_b'), Δw_r = δ_r (x' − w_r)
        move_kernel(self._raw, self._rules, b1, np.asarray(x, dtype=np.float64))
        return b1

    # ------------------------------------------------- the learner's compiled step
    @property
    def capacity(self) -> int:
        """Number of units the arrays hold before they grow (the length of a trace array)."""
        return self.arrays.q.shape[0]

    def new_traces(self) -> np.ndarray:
        """An all-zero trace array of the map's capacity (for ``use_traces``)."""
        return np.zeros_like(self.arrays.q)

    def use_traces(self, traces: np.ndarray) -> np.ndarray:
        """Make ``traces`` (capacity rows or fewer, M columns) the map's eligibility traces and return the
        previous ones: several robots sharing one map each keep their own traces. A shorter array (the map
        grew meanwhile) is padded with zeros."""
        if traces.shape[0] < self.capacity:
            grown = self.new_traces()
            grown[: traces.shape[0]] = traces
            traces = grown
        previous = self.arrays.traces
        self._use(self.arrays._replace(traces=traces))
        return previous

    def clear_traces(self, units: np.ndarray) -> None:
        """Set every trace of the given units to 0."""
        self.arrays.traces[units] = 0.0

    def td_update(
        self,
        active: np.ndarray,
        n_decay: int,
        n_update: int,
        pair: Pair,
        rule: TDRule,
        alpha: float,
        target: float,
    ) -> float:
        """Step 6 of section 2.3 on the map's Q-values and traces (``sb3_cq.map.kernels.trace_td_kernel``):
        δ = target − Q(i, a) for the pair (i, a); the traces of ``active[:n_decay]`` × λγ (``rule.decay``),
        the pair's replacing traces; ΔQ = α δ e on ``active[:n_update]``. Returns δ."""
        return trace_td_kernel(self._raw, active, n_decay, n_update, tuple(pair), rule.decay, alpha, target)

    def prune_traces(self, active: np.ndarray, n: int, cutoff: float) -> int:
        """Set to 0 the traces of the units of ``active[:n]`` whose largest trace is at most ``cutoff`` and
        keep the others, in order, first in ``active``; returns how many are kept."""
        return prune_kernel(self.arrays.traces, active, n, cutoff)

    def neighborhood(self, unit: int, x: np.ndarray, scale: float, blend: tuple) -> None:
        """``neighbor_smoothing`` (beyond the paper): write into ``blend`` (a ``sb3_cq.map.kernels.Blend`` as
        a plain tuple) the unit b' = ``unit`` nearest to x and its neighbours with their normalised Gaussian
        weights, σ = ``scale`` times b''s distance to its nearest neighbour
        (``sb3_cq.map.kernels.neighborhood_kernel``)."""
        neighborhood_kernel(self._raw, unit, np.asarray(x, dtype=np.float64), scale, blend)

    def smoothed_select(self, blend: tuple, continuous: bool, blend_scale: float) -> tuple[Pair, float]:
        """Step 5 on Q̃(x, ·) = Σ_j w_j Q(j, ·) over ``blend``: the pair (b', l, right, left) and Q̃(x, a)
        (``sb3_cq.map.kernels.smoothed_select_kernel``; Q̃(x, ·) is left in the blend's ``row``)."""
        pair, value = smoothed_select_kernel(self.arrays.q, blend, continuous, blend_scale)
        return Pair(*pair), value

    def td_update_smoothed(
        self,
        active: np.ndarray,
        counts: tuple[int, int],
        pair: Pair,
        blend: tuple,
        rates: tuple[float, float],
        target: float,
    ) -> float:
        """``td_update`` with the pair's Q read through its blend (``sb3_cq.map.kernels.smoothed_td_kernel``):
        ``counts`` = (n_decay, n_update), ``rates`` = (λγ, α). Returns δ."""
        n_decay, n_update = counts
        return smoothed_td_kernel(self._raw, active, n_decay, n_update, tuple(pair), blend, rates, target)

    def step_inside(
        self,
        td: tuple,
        pair: Pair,
        x: np.ndarray,
        active: np.ndarray,
        n_active: int,
        step: tuple,
        blends: tuple | None = None,
    ) -> InsideStep:
        """
        One whole learning step when x' (float32 or float64, shape (D,)) needs no new unit and the next action
        is greedy,
        in one compiled call (``sb3_cq.map.kernels.inside_step_kernel``): b', b'' (steps 3-4), rule 1D, the
        selection at b' (step 5), the TD update of the pair (i, a) with target z + γ Q(i', a') or, with
        R-learning, z − ρ + Q(i', a') (step 6, traces of ``active[:n_active]``) and rule 2's moves.

        :param td: The learner's ``TDRule`` as a plain tuple (``sb3_cq.map.kernels``: why).
        :param pair: The current pair (i, a).
        :param step: (z, α, ρ) of this step, and ς with ``blends``.
        :param blends: ``neighbor_smoothing`` (beyond the paper): the ``Blend`` of the pair (i, a) and the
            one to write for (i', a'), as plain tuples; then ``sb3_cq.map.kernels.smooth_step_kernel`` runs
            instead.
        :return: an ``InsideStep``; with status STEP_NEEDS_GENERAL_PATH nothing was changed.
        """
        # the typed entry point of x's dtype (``_typed_inside_step``) unboxes the Pair as the plain tuple
        # of its signature; numba's dispatcher would type a NamedTuple apart, so it is given a plain tuple
        entry = _INSIDE_STEP_ENTRIES.get(x.dtype) if x.ndim == 1 and x.flags.carray else None
        kernel_pair = pair if entry is not None else tuple(pair)
        while True:
            if blends is None:
                reward, alpha, rho = step
                args = (self._raw, self._rules, td, kernel_pair, x, active, n_active, reward, alpha, rho)
                status, next_pair, values = (entry or _typed_inside_step(args))(*args)
            else:  # neighbor_smoothing: its own compiled step, through numba's dispatcher
                status, next_pair, values = smooth_step_kernel(
                    self._raw, self._rules, td, tuple(pair), x, active, n_active, step, blends
                )
            if status != STEP_GROW_DEGREE:
                # the named results from the kernel's plain tuples by tuple.__new__, the C constructor:
                # the same InsideStep and Pair as InsideStep(status, Pair(*next_pair), *values), without
                # their two Python-level __new__ calls on the common step
                return _tuple_new(InsideStep, (status, _tuple_new(Pair, next_pair), *values))
            if not self._grow_degree():  # a unit's adjacency row is full (rare): widen it and redo the step
                # or, at the limit, leave the step to the learner's general path, which makes no such edge
                return InsideStep(STEP_NEEDS_GENERAL_PATH, Pair(*next_pair), *values)

    # -------------------------------------------------------------- state I/O
    def get_state(self) -> dict[str, Any]:
        """The whole map as numpy arrays and Python scalars (see ``set_state``)."""
        edges = np.array(list(self.iter_edges()), dtype=np.int64).reshape(-1, 2)
        return {
            "positions": self.positions.copy(),
            "q_values": self.q_values.copy(),
            "traces": self.traces.copy(),
            "edges": edges,
        }

    def check_state(self, state: dict[str, Any]) -> MapState:
        """Check a map state (see ``set_state``) without changing anything:
        ``sb3_cq.map.limits.check_map_state`` for this map's D and M.

        :return: the positions, Q-values, traces and edges as arrays (no copies)
        :raises InvalidMapStateError: naming the entry and what was expected
        """
        return check_map_state(state, self.obs_dim, self.n_actions)

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a map saved by ``get_state`` (same D and M), after ``check_state``."""
        pos, q, e, edges = self.check_state(state)
        n = len(pos)
        cap = limits.capacity_for(n)
        # the adjacency rows exactly as add_edge() would build them edge after edge (each edge is new, as
        # check_state verified): row i lists i's neighbours in the order of the edges, the width is the
        # smallest power-of-two multiple of the initial one that holds the largest degree
        owners = edges.ravel()  # edge k's ends, in order: (i_k, j_k)
        others = edges[:, ::-1].ravel()
        deg = np.bincount(owners, minlength=cap).astype(np.int64)
        width = limits.width_for(int(deg.max()) if len(deg) else 0)
        m = limits.empty_arrays(self.obs_dim, self.n_actions, cap, width)
        m.positions_t.T[:n], m.q[:n], m.traces[:n] = pos, q, e
        m.sqnorm[:n] = np.einsum("ij,ij->i", pos, pos)
        if len(owners):
            order = np.argsort(owners, kind="stable")
            sorted_owners = owners[order]
            starts = np.concatenate(([0], np.cumsum(deg)[:-1]))
            rank = np.arange(len(owners)) - starts[sorted_owners]
            m.neighbors[sorted_owners, rank] = others[order]
        m.degree[:] = deg
        m.counts[:] = (n, len(edges))
        self._use(m)
