"""The compiled per-step kernels of the map and the learner (numba ``@njit(cache=True)``, numpy arrays only).

Each kernel works on arrays the map (``sb3_cq.map.itpm.ITPM``) owns and passes in itself: no other module
calls these with the map's arrays. The section-3.2 blend is written once here (``blend_q_kernel``,
``blend_action_kernel``), and so is the rule that inserts a unit (``needs_new_unit``, step 4 of section
2.3); every kernel and the learner's Python path call them, so the compiled and the Python paths give
bit-identical results.

The named structures
--------------------
The map's arrays travel as one ``MapArrays``, the current situation-action pair (i, a) as one ``Pair``, the
self-organising rates as ``MapRules`` and the TD constants of a learner as ``TDRule``: a new piece of map or
learner state is one field, not one more positional argument in four signatures. At the Python boundary a
kernel takes each structure as a *plain tuple* (``tuple(arrays)``, in the field order) and names it again
inside (``MapArrays(*arrays)``, which numba compiles away), and returns plain tuples of at most three
values, which the map wraps in named results (``sb3_cq.map.itpm.InsideStep``). The reason is measured: numba's
dispatcher types a plain tuple of arrays in C (about 0.4 µs over the same arrays passed one by one) but a
namedtuple in Python (about 4 µs a call), and boxing a returned namedtuple costs another 3 µs; the common
learning step (``inside_step_kernel``) runs 20,000+ times a second.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = [
    "COUNT_EDGES",
    "COUNT_UNITS",
    "EDGE_ADDED",
    "EDGE_ROW_FULL",
    "EDGE_UNCHANGED",
    "MAX_ABS_VALUE",
    "MAX_BLEND",
    "STEP_DONE",
    "STEP_EXPLORED",
    "STEP_GROW_DEGREE",
    "STEP_NEEDS_GENERAL_PATH",
    "Blend",
    "MapArrays",
    "MapRules",
    "Pair",
    "TDRule",
    "new_blend",
]

# results of add_edge_kernel
EDGE_UNCHANGED = 0  # i = j (no self-loops) or the edge exists: nothing to do
EDGE_ADDED = 1
EDGE_ROW_FULL = 2  # a unit's adjacency row is full: nothing changed, the caller widens the array

# status of inside_step_kernel
STEP_NEEDS_GENERAL_PATH = 0  # x' needs a new unit (outside every receptive field) or the map is empty
STEP_DONE = 1  # the whole step was done
STEP_GROW_DEGREE = 2  # a unit's adjacency row is full: nothing changed, widen it and call again
STEP_EXPLORED = 3  # the whole step was done, and the exploration bonus chose an a' that is not greedy in Q

# the slots of MapArrays.counts
# the largest |value| of a restored position or Q-value (and ρ): far beyond any learnt value, and far enough
# from overflow that squares of differences (distances, the continuous blend) stay finite. A situation x'
# beyond it is left to the general path (locate_kernel), which refuses it (no unit is made or moved there)
MAX_ABS_VALUE = 1e100

COUNT_UNITS = 0  # units in the map
COUNT_EDGES = 1  # undirected edges


class MapArrays(NamedTuple):
    """The map's arrays (section 2: a unit is b_i = (w_i, {Q(i, ϱ)}, {e(i, ϱ)}), plus the edges), each with
    room for ``capacity`` units. Kernels take them as one argument; ``sb3_cq.map.itpm.ITPM`` owns them."""

    positions_t: np.ndarray  # (D, capacity) float64: w_i, transposed for the nearest-unit search
    scratch: np.ndarray  # (capacity,) float64: the search's squared distances
    sqnorm: np.ndarray  # (capacity,) float64: |w_i|², kept in step with the positions
    neighbors: np.ndarray  # (capacity, width) int64: row i holds the degree[i] neighbours of i, then padding
    degree: np.ndarray  # (capacity,) int64: neighbours of each unit
    q: np.ndarray  # (capacity, M) float64: Q(i, ϱ)
    traces: np.ndarray  # (capacity, M) float64: e(i, ϱ) (the robot being stepped; ITPM.use_traces)
    counts: np.ndarray  # (2,) int64: [units, edges] (slots COUNT_UNITS, COUNT_EDGES)
    visits: np.ndarray  # (capacity, M) float64: N(i, ϱ), the selections of ϱ in unit i (exploration_bonus)


class MapRules(NamedTuple):
    """The map's constants (section 2.2, note 2)."""

    receptive_field: float  # k_r
    nearest_rate: float  # δ
    neighbor_rate: float  # δ_r


class Pair(NamedTuple):
    """A situation-action pair (i, a) (section 3): the unit i, the best discrete action l (the action itself
    in discrete mode) and the section-3.2 blend weights toward l+1 and l−1 (both 0 for a discrete action)."""

    unit: int  # i (-1: no current situation)
    best: int  # l
    right: float
    left: float


#: The pair of a learner with no current situation (before ``start``, after ``end_episode``).
NO_PAIR = Pair(-1, 0, 0.0, 0.0)


class TDRule(NamedTuple):
    """A learner's TD constants (section 3)."""

    decay: float  # λγ, the trace decay in every variant
    gamma: float  # γ
    average: bool  # R-learning (3.3) instead of discounted Sarsa(λ) (3.1, 3.2)
    continuous: bool  # the section-3.2 blend instead of the greedy discrete action
    actions: np.ndarray  # (M,) float64: a_0 < ... < a_{M−1}
    blend_scale: float  # κ: the blend weights are κ / (2 + d²) (section 3.2: κ = 1; ContinuousActionQ)
    exploration_bonus: float  # c: selection by Q(i, ϱ) + c / √(1 + N(i, ϱ)) (the paper: 0; ContinuousActionQ)


@njit(cache=True)
def needs_new_unit(nearest: int, distance: float, receptive_field: float, failure: bool) -> bool:
    # step 4 of section 2.3: a unit is inserted from the reflex when the map is empty, x' lies outside the
    # receptive field of its nearest unit b' (‖x' − w_b'‖ > k_r, note 1), or x' is a failure state
    return nearest < 0 or not distance <= receptive_field or failure


@njit(cache=True)
def nearest_two_kernel(pos_t: np.ndarray, n: int, x: np.ndarray, s: np.ndarray) -> tuple[int, float, int]:
    # b', ‖x − w_b'‖ and b'' by exact Euclidean distance (note 1); ties go to the lower index.
    # pos_t is the transposed position array (D, capacity) and s a scratch row (capacity): the squared
    # distances ‖x − w_i‖² = Σ_j (w_ij − x_j)² are summed over j in order for all units at once (the
    # same operations, in the same order, per unit as a unit-by-unit loop, but vectorisable)
    for i in range(n):
        s[i] = 0.0
    for j in range(x.shape[0]):
        xj = x[j]
        row = pos_t[j]
        for i in range(n):
            t = row[i] - xj
            s[i] += t * t
    b1, b2 = -1, -1
    d1, d2 = np.inf, np.inf
    for i in range(n):
        v = s[i]
        if v < d1:
            b2, d2 = b1, d1
            b1, d1 = i, v
        elif v < d2:
            b2, d2 = i, v
    return b1, math.sqrt(d1), b2


@njit(cache=True)
def move_kernel(arrays: tuple, rules: tuple, b: int, x: np.ndarray) -> None:
    # rule 2 (section 2.2): Δw_b' = δ (x' − w_b'), Δw_r = δ_r (x' − w_r) for each neighbour r of b', in the
    # order of b's adjacency row (each unit's move depends on x' and itself only)
    m = MapArrays(*arrays)
    rule = MapRules(*rules)
    pos = m.positions_t.T
    s = 0.0
    for j in range(x.shape[0]):
        pos[b, j] += rule.nearest_rate * (x[j] - pos[b, j])
        s += pos[b, j] * pos[b, j]
    m.sqnorm[b] = s
    for k in range(m.degree[b]):
        r = m.neighbors[b, k]
        s = 0.0
        for j in range(x.shape[0]):
            pos[r, j] += rule.neighbor_rate * (x[j] - pos[r, j])
            s += pos[r, j] * pos[r, j]
        m.sqnorm[r] = s


@njit(cache=True)
def add_edge_kernel(arrays: tuple, i: int, j: int) -> int:
    # the edge i–j in the padded adjacency array (row i: the degree[i] neighbours of i, then padding):
    # EDGE_UNCHANGED, EDGE_ADDED (the edge count goes up by one) or EDGE_ROW_FULL (nothing changed: the
    # caller widens the array)
    m = MapArrays(*arrays)
    if i == j:
        return EDGE_UNCHANGED
    for k in range(m.degree[i]):
        if m.neighbors[i, k] == j:
            return EDGE_UNCHANGED
    width = m.neighbors.shape[1]
    if m.degree[i] >= width or m.degree[j] >= width:
        return EDGE_ROW_FULL
    m.neighbors[i, m.degree[i]] = j
    m.neighbors[j, m.degree[j]] = i
    m.degree[i] += 1
    m.degree[j] += 1
    m.counts[COUNT_EDGES] += 1
    return EDGE_ADDED


@njit(cache=True)
def blend_q_kernel(q: np.ndarray, pair: tuple) -> float:
    # section 3.2: Q(i, a) = (Q(i,l) + right Q(i,l+1) + left Q(i,l−1)) / (1 + right + left), or Q(i, l)
    # for a discrete action (right = left = 0)
    p = Pair(*pair)
    q_sa = q[p.unit, p.best]
    if p.right == 0.0 and p.left == 0.0:
        return q_sa
    if p.right != 0.0:
        q_sa += p.right * q[p.unit, p.best + 1]
    if p.left != 0.0:
        q_sa += p.left * q[p.unit, p.best - 1]
    return q_sa / (1.0 + p.right + p.left)


@njit(cache=True)
def blend_action_kernel(actions: np.ndarray, pair: tuple) -> float:
    # section 3.2: a = a_l + right (a_{l+1} − a_l) + left (a_{l−1} − a_l) (the unit is not read)
    p = Pair(*pair)
    a = actions[p.best]
    if p.right != 0.0:
        a += p.right * (actions[p.best + 1] - actions[p.best])
    if p.left != 0.0:
        a += p.left * (actions[p.best - 1] - actions[p.best])
    return a


@njit(cache=True)
def _apply_td(q: np.ndarray, e: np.ndarray, active: np.ndarray, n_update: int, step: float) -> None:
    # step 6's ΔQ(i, ϱ) = α δ e(i, ϱ) on the units active[:n_update], step = α δ (section 2.3)
    for a in range(n_update):
        i = active[a]
        for k in range(q.shape[1]):
            q[i, k] += step * e[i, k]


@njit(cache=True)
def trace_td_kernel(
    arrays: tuple,
    active: np.ndarray,
    n_decay: int,
    n_update: int,
    pair: tuple,
    decay: float,  # λγ
    alpha: float,  # α
    target: float,
) -> float:
    # δ = target − Q(i, a), target = z + γ Q(i', a') (3.1, 3.2) or z − ρ + Q(i', a') (3.3), with Q(i, a)
    # the section-3.2 blend for a continuous action;
    # 6.1: e × λγ on the units active before this step, then the current pair's replacing trace(s);
    # 6.2: ΔQ(j, ϱ) = α δ e(j, ϱ) on every active unit. Returns δ.
    m = MapArrays(*arrays)
    p = Pair(*pair)
    q, e = m.q, m.traces
    delta = target - blend_q_kernel(q, pair)
    for a in range(n_decay):
        i = active[a]
        for k in range(e.shape[1]):
            e[i, k] *= decay
    if p.right != 0.0 or p.left != 0.0:
        norm = 1.0 + p.right + p.left
        e[p.unit, p.best] = 1.0 / norm
        if p.right != 0.0:
            e[p.unit, p.best + 1] = p.right / norm
        if p.left != 0.0:
            e[p.unit, p.best - 1] = p.left / norm
    else:
        e[p.unit, p.best] = 1.0
    _apply_td(q, e, active, n_update, alpha * delta)
    return delta


@njit(cache=True)
def select_kernel(
    q: np.ndarray, unit: int, continuous: bool, blend_scale: float
) -> tuple[tuple[int, int, float, float], float]:
    # step 5 at a unit: the greedy discrete action l (3.1) or, in continuous mode, l with its blend weights
    # (3.2), each multiplied by κ = blend_scale (the paper: 1, which changes no bit); returns the pair
    # (i', a') and Q(i', a')
    n_actions = q.shape[1]
    best = 0  # l
    q_best = q[unit, 0]
    for k in range(1, n_actions):
        if q[unit, k] > q_best:  # the first maximum: the lowest index on ties
            best = k
            q_best = q[unit, k]
    right = 0.0
    left = 0.0
    if continuous:
        if best > 0:
            d = q_best - q[unit, best - 1]
            left = blend_scale / (2.0 + d * d)  # left = κ / (2 + (Q(i,l) − Q(i,l−1))²)
        if best < n_actions - 1:
            d = q_best - q[unit, best + 1]
            right = blend_scale / (2.0 + d * d)  # right = κ / (2 + (Q(i,l) − Q(i,l+1))²)
    pair = (unit, best, right, left)
    return pair, blend_q_kernel(q, pair)  # Q(i', a')


@njit(cache=True)
def optimistic_select_kernel(
    q: np.ndarray, visits: np.ndarray, unit: int, continuous: bool, blend_scale: float, bonus: float
) -> tuple[tuple[int, int, float, float], float, bool]:
    # step 5 with a count-based exploration bonus (beyond the paper; ContinuousActionQ's exploration_bonus):
    # the selection of select_kernel applied to the optimistic scores u(i, ϱ) = Q(i, ϱ) + c / √(1 + N(i, ϱ))
    # in place of Q(i, ϱ): l = argmax u (the first maximum) and, in continuous mode, the section-3.2 weights
    # κ / (2 + (u(i,l) − u(i,l±1))²). The bonus is MBIE-EB's β / √n(s, a) (Strehl & Littman 2008), with
    # 1 + N so that an untried action gets c. It enters the selection only: Q(i', a'), returned for the TD
    # target, is the section-3.2 blend of Q itself with those weights. Also returns whether l is greedy in Q
    # (Q(i, l) = max Q(i, ·); R-learning updates ρ after greedy steps only, 3.3)
    n_actions = q.shape[1]
    best = 0
    u_best = q[unit, 0] + bonus / math.sqrt(1.0 + visits[unit, 0])
    q_max = q[unit, 0]
    for k in range(1, n_actions):
        u = q[unit, k] + bonus / math.sqrt(1.0 + visits[unit, k])
        if u > u_best:
            best = k
            u_best = u
        if q[unit, k] > q_max:
            q_max = q[unit, k]
    right = 0.0
    left = 0.0
    if continuous:
        if best > 0:
            d = u_best - (q[unit, best - 1] + bonus / math.sqrt(1.0 + visits[unit, best - 1]))
            left = blend_scale / (2.0 + d * d)
        if best < n_actions - 1:
            d = u_best - (q[unit, best + 1] + bonus / math.sqrt(1.0 + visits[unit, best + 1]))
            right = blend_scale / (2.0 + d * d)
    pair = (unit, best, right, left)
    return pair, blend_q_kernel(q, pair), q[unit, best] == q_max


@njit(cache=True)
def locate_kernel(arrays: tuple, rules: tuple, x: np.ndarray) -> tuple[int, int]:
    # The opening of the compiled inside step (inside_step_kernel, smooth_step_kernel): steps 3-4 of
    # section 2.3 (b', ‖x' − w_b'‖ and b'') and rule 1D (section 2.2: the edge b'–b'' created if absent).
    # Returns (status, b'): STEP_DONE when the step goes on at b'; STEP_NEEDS_GENERAL_PATH when the map is
    # empty (b' = -1), x' needs a new unit or holds a value beyond ±MAX_ABS_VALUE (the general path refuses
    # it: a unit moved there would leave a map no file could hold); STEP_GROW_DEGREE when b''s adjacency row
    # is full (nothing changed)
    m = MapArrays(*arrays)
    n_units = m.counts[COUNT_UNITS]
    if n_units == 0:
        return STEP_NEEDS_GENERAL_PATH, -1
    b1, dist, b2 = nearest_two_kernel(m.positions_t, n_units, x, m.scratch)
    if needs_new_unit(b1, dist, MapRules(*rules).receptive_field, False):
        return STEP_NEEDS_GENERAL_PATH, b1
    for k in range(x.shape[0]):
        if abs(x[k]) > MAX_ABS_VALUE:
            return STEP_NEEDS_GENERAL_PATH, b1
    if b2 < 0:
        b2 = b1  # a one-unit map: b' = b'' (section 2.2)
    if add_edge_kernel(arrays, b1, b2) == EDGE_ROW_FULL:  # rule 1D: create the edge b'–b'' if absent
        return STEP_GROW_DEGREE, b1
    return STEP_DONE, b1


@njit(cache=True)
def inside_step_kernel(
    arrays: tuple,
    rules: tuple,
    td: tuple,
    pair: tuple,
    x: np.ndarray,
    active: np.ndarray,
    n_active: int,
    reward: float,  # z
    alpha: float,  # α
    rho: float,  # ρ
) -> tuple[int, tuple[int, int, float, float], tuple[float, float]]:
    # One step when x' needs no new unit and the selection is greedy, in the general path's order: steps 3-4
    # (b', ‖x' − w_b'‖ and b''), rule 1D (edges do not touch Q), step 5 (the greedy or continuous selection
    # at b'), step 6 (trace_td_kernel on the pair (i, a) with the traces of active[:n_active]) and rule 2's
    # moves. Returns (status, the next pair (i', a'), (δ, a')); a status other than STEP_DONE or
    # STEP_EXPLORED changes nothing (see their definitions). With an exploration bonus c > 0 the selection
    # is optimistic_select_kernel's and the visit N(b', l') is counted.
    status, b1 = locate_kernel(arrays, rules, x)  # steps 3-4, rule 1D
    if status != STEP_DONE:
        return status, (b1, 0, 0.0, 0.0), (0.0, 0.0)
    m = MapArrays(*arrays)
    t = TDRule(*td)
    greedy = True
    if t.exploration_bonus > 0.0:  # beyond the paper: the count bonus, and the visit counted
        next_pair, q_next, greedy = optimistic_select_kernel(
            m.q, m.visits, b1, t.continuous, t.blend_scale, t.exploration_bonus
        )
        m.visits[b1, next_pair[1]] += 1.0
    else:
        next_pair, q_next = select_kernel(m.q, b1, t.continuous, t.blend_scale)
    # TD target: discounted z + γ Q(i', a') (3.1, 3.2); average reward z − ρ + Q(i', a') (3.3)
    target = reward - rho + q_next if t.average else reward + t.gamma * q_next
    delta = trace_td_kernel(arrays, active, n_active, n_active, pair, t.decay, alpha, target)
    move_kernel(arrays, rules, b1, x)  # rule 2 (section 2.2)
    # step 8's action a' (section 3.2's blend; the discrete action itself when right = left = 0)
    status = STEP_DONE if greedy else STEP_EXPLORED
    return status, next_pair, (delta, blend_action_kernel(t.actions, next_pair))


@njit(cache=True)
def prune_kernel(e: np.ndarray, active: np.ndarray, n: int, cutoff: float) -> int:
    # Drop the active units whose largest trace is at most the cutoff (their traces set to exactly 0),
    # keeping the others' order at the front of ``active``; returns how many are kept. A NaN trace keeps
    # its unit (as numpy's max, which propagates NaN).
    k = 0
    for a in range(n):
        i = active[a]
        mx = e[i, 0]
        for c in range(1, e.shape[1]):
            v = e[i, c]
            if v != v or mx != mx:
                mx = np.nan
                break
            if v > mx:
                mx = v
        if mx <= cutoff:
            for c in range(e.shape[1]):
                e[i, c] = 0.0
        else:
            active[k] = i
            k += 1
    return k


# ---------------------------------------------------------------- neighbor_smoothing (beyond the paper)
#: The most units one smoothed reading may blend: a unit and its neighbours (``limits.MAX_DEGREE``).
MAX_BLEND = 1 + 1024  # = 1 + sb3_cq.map.limits.MAX_DEGREE (tests/test_smoothing.py checks it)


class Blend(NamedTuple):
    """``neighbor_smoothing`` (beyond the paper): the units whose Q-values a situation x is read from, the
    winner b' first and then its ITPM neighbours, with their normalised Gaussian weights; and the blended
    Q̃(x, ·). Each robot holds one for its current pair (i, a) and one for the next (i', a')."""

    units: np.ndarray  # (MAX_BLEND,) int64: b', then the neighbours of b' in increasing order
    weights: np.ndarray  # (MAX_BLEND,) float64: w_j, summing to 1
    size: np.ndarray  # (1,) int64: how many entries of units / weights are used
    row: np.ndarray  # (1, M) float64: Q̃(x, ϱ) = Σ_j w_j Q(j, ϱ), read at the last selection or TD update


def new_blend(n_actions: int) -> Blend:
    """An empty ``Blend`` for M = ``n_actions`` actions (no unit)."""
    return Blend(
        np.zeros(MAX_BLEND, dtype=np.int64),
        np.zeros(MAX_BLEND, dtype=np.float64),
        np.zeros(1, dtype=np.int64),
        np.zeros((1, n_actions), dtype=np.float64),
    )


@njit(cache=True)
def neighborhood_kernel(arrays: tuple, unit: int, x: np.ndarray, scale: float, blend: tuple) -> None:
    # neighbor_smoothing ς (beyond the paper; fuzzy Q-learning, Glorennec & Jouffe 1997; normalised RBF
    # networks, Moody & Darken 1989): the units j in {b'} ∪ N(b') with w_j = g_j / Σ_k g_k,
    # g_j = exp(−‖x − w_j‖² / (2σ²)) and σ = ς · min_{r ∈ N(b')} ‖w_r − w_b'‖ (Moody & Darken's width from
    # the nearest centre). Each g_j is divided by g_b' (the same factor for all: the normalised weights do
    # not change) so that the winner's is exactly 1 and none underflows to 0/0. With no neighbour, ς = 0 or
    # a neighbour on b' itself, b' alone with w = 1: the paper's reading.
    m = MapArrays(*arrays)
    b = Blend(*blend)
    pos = m.positions_t.T
    b.units[0] = unit
    b.weights[0] = 1.0
    b.size[0] = 1
    degree = m.degree[unit]
    if degree == 0 or not scale > 0.0:
        return
    # the neighbours in increasing order (insertion sort of a few): the sums below then do not depend on the
    # order of b''s adjacency row, which a restored map (ITPM.set_state) builds otherwise than learning did
    for k in range(degree):
        r = m.neighbors[unit, k]
        c = k + 1
        while c > 1 and b.units[c - 1] > r:
            b.units[c] = b.units[c - 1]
            c -= 1
        b.units[c] = r
    nearest = np.inf  # min ‖w_r − w_b'‖² over the neighbours r
    for k in range(degree):
        r = b.units[k + 1]
        s = 0.0
        for j in range(x.shape[0]):
            t = pos[r, j] - pos[unit, j]
            s += t * t
        nearest = min(nearest, s)
    if not nearest > 0.0:
        return
    own = 0.0  # ‖x − w_b'‖²
    for j in range(x.shape[0]):
        t = x[j] - pos[unit, j]
        own += t * t
    two_sigma2 = 2.0 * scale * scale * nearest  # 2σ²
    total = 1.0
    for k in range(degree):
        r = b.units[k + 1]
        s = 0.0
        for j in range(x.shape[0]):
            t = x[j] - pos[r, j]
            s += t * t
        g = math.exp(-(s - own) / two_sigma2)  # g_r / g_b'
        b.weights[k + 1] = g
        total += g
    for k in range(degree + 1):
        b.weights[k] /= total
    b.size[0] = degree + 1


@njit(cache=True)
def smoothed_row_kernel(q: np.ndarray, blend: tuple) -> None:
    # Q̃(x, ϱ) = Σ_j w_j Q(j, ϱ) for every action ϱ, into blend.row (with b' alone, w = 1: Q(b', ϱ) exactly)
    b = Blend(*blend)
    for c in range(q.shape[1]):
        v = 0.0
        for k in range(b.size[0]):
            v += b.weights[k] * q[b.units[k], c]
        b.row[0, c] = v


@njit(cache=True)
def smoothed_select_kernel(
    q: np.ndarray, blend: tuple, continuous: bool, blend_scale: float
) -> tuple[tuple[int, int, float, float], float]:
    # step 5 on the blended Q̃(x', ·) of the winner b' = blend.units[0]: the greedy l, or l with its
    # section-3.2 weights computed from Q̃; returns the pair (b', l, right, left) and Q̃(x', a')
    b = Blend(*blend)
    smoothed_row_kernel(q, blend)
    (_, best, right, left), value = select_kernel(b.row, 0, continuous, blend_scale)
    return (b.units[0], best, right, left), value


@njit(cache=True)
def smoothed_td_kernel(
    arrays: tuple,
    active: np.ndarray,
    n_decay: int,
    n_update: int,
    pair: tuple,
    blend: tuple,
    rates: tuple,  # (λγ, α)
    target: float,
) -> float:
    # trace_td_kernel with the pair's Q read through its blend: δ = target − Q̃(x, a), Q̃(x, a) the
    # section-3.2 blend of Q̃(x, ·) (Q̃(x, l) in discrete mode); 6.1 the traces of active[:n_decay] × λγ, then
    # the pair's replacing traces, each unit's share of Q̃(x, a): e(j, ϱ) = w_j c_ϱ with c_l = 1 / (1 + right
    # + left), c_{l±1} = right or left / (1 + right + left) (1 for a discrete action): the gradient of
    # Q̃(x, a) in Q(j, ϱ), so that 6.2's ΔQ(j, ϱ) = α δ e(j, ϱ) credits δ to each unit in proportion to w_j
    # (gradient TD on the normalised features, Sutton & Barto 2018, 12.2). Returns δ.
    m = MapArrays(*arrays)
    p = Pair(*pair)
    b = Blend(*blend)
    decay, alpha = rates
    q, e = m.q, m.traces
    smoothed_row_kernel(q, blend)
    delta = target - blend_q_kernel(b.row, (0, p.best, p.right, p.left))
    for a in range(n_decay):
        i = active[a]
        for k in range(e.shape[1]):
            e[i, k] *= decay
    norm = 1.0 + p.right + p.left
    for k in range(b.size[0]):
        j, w = b.units[k], b.weights[k]
        if p.right != 0.0 or p.left != 0.0:
            e[j, p.best] = w * (1.0 / norm)
            if p.right != 0.0:
                e[j, p.best + 1] = w * (p.right / norm)
            if p.left != 0.0:
                e[j, p.best - 1] = w * (p.left / norm)
        else:
            e[j, p.best] = w
    _apply_td(q, e, active, n_update, alpha * delta)
    return delta


@njit(cache=True)
def smooth_step_kernel(
    arrays: tuple,
    rules: tuple,
    td: tuple,
    pair: tuple,
    x: np.ndarray,
    active: np.ndarray,
    n_active: int,
    step: tuple,  # (z, α, ρ, ς)
    blends: tuple,  # (the Blend of the pair (i, a), the Blend written for (i', a'))
) -> tuple[int, tuple[int, int, float, float], tuple[float, float]]:
    # inside_step_kernel with neighbor_smoothing: the same steps in the same order, with step 5's selection
    # on Q̃(x', ·) over b' and its neighbours (neighborhood_kernel, into blends[1]) and step 6 through the
    # pair's blend (smoothed_td_kernel); the units of blends[0] must be among active[:n_active]
    status, b1 = locate_kernel(arrays, rules, x)  # steps 3-4, rule 1D
    if status != STEP_DONE:
        return status, (b1, 0, 0.0, 0.0), (0.0, 0.0)
    m = MapArrays(*arrays)
    t = TDRule(*td)
    reward, alpha, rho, scale = step
    current, following = blends
    neighborhood_kernel(arrays, b1, x, scale, following)  # after rule 1D, before rule 2: the map x' meets
    next_pair, q_next = smoothed_select_kernel(m.q, following, t.continuous, t.blend_scale)
    target = reward - rho + q_next if t.average else reward + t.gamma * q_next  # 3.3 / 3.1, 3.2
    delta = smoothed_td_kernel(arrays, active, n_active, n_active, pair, current, (t.decay, alpha), target)
    move_kernel(arrays, rules, b1, x)  # rule 2 (section 2.2)
    return STEP_DONE, next_pair, (delta, blend_action_kernel(t.actions, next_pair))
