"""The compiled per-step kernels of the map and the learner (numba ``@njit(cache=True)``, numpy arrays only).

Each kernel works on arrays the map (``sb3_cq.itpm.ITPM``) owns and passes in itself: no other module calls
these with the map's arrays. The section-3.2 blend is written once here (``blend_q_kernel``,
``blend_action_kernel``) and called by every kernel that needs it; the Python functions
``sb3_cq.selection.blended_q``/``blended_action`` perform the same operations in the same order, so the
compiled and the Python paths give bit-identical results.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "EDGE_ADDED",
    "EDGE_ROW_FULL",
    "EDGE_UNCHANGED",
    "STEP_DONE",
    "STEP_GROW_DEGREE",
    "STEP_NEEDS_GENERAL_PATH",
]

# results of add_edge_kernel
EDGE_UNCHANGED = 0  # i = j (no self-loops) or the edge exists: nothing to do
EDGE_ADDED = 1
EDGE_ROW_FULL = 2  # a unit's adjacency row is full: nothing changed, the caller widens the array

# status of inside_step_kernel
STEP_NEEDS_GENERAL_PATH = 0  # x' is outside every receptive field, or the map is empty: nothing changed
STEP_DONE = 1  # the whole step was done
STEP_GROW_DEGREE = 2  # a unit's adjacency row is full: nothing changed, widen it and call again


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
def move_kernel(
    pos: np.ndarray,
    sqnorm: np.ndarray,
    b: int,
    nbrs: np.ndarray,
    x: np.ndarray,
    nearest_rate: float,  # δ
    neighbor_rate: float,  # δ_r
) -> None:
    # rule 2 (section 2.2): Δw_b' = δ (x' − w_b'), Δw_r = δ_r (x' − w_r) for each neighbour r of b'
    s = 0.0
    for j in range(x.shape[0]):
        pos[b, j] += nearest_rate * (x[j] - pos[b, j])
        s += pos[b, j] * pos[b, j]
    sqnorm[b] = s
    for k in range(nbrs.shape[0]):
        r = nbrs[k]
        s = 0.0
        for j in range(x.shape[0]):
            pos[r, j] += neighbor_rate * (x[j] - pos[r, j])
            s += pos[r, j] * pos[r, j]
        sqnorm[r] = s


@njit(cache=True)
def add_edge_kernel(nbr: np.ndarray, deg: np.ndarray, i: int, j: int) -> int:
    # the edge i–j in the padded adjacency array (row i: the deg[i] neighbours of i, then padding):
    # EDGE_UNCHANGED, EDGE_ADDED or EDGE_ROW_FULL (nothing changed: the caller widens the array)
    if i == j:
        return EDGE_UNCHANGED
    for k in range(deg[i]):
        if nbr[i, k] == j:
            return EDGE_UNCHANGED
    if deg[i] >= nbr.shape[1] or deg[j] >= nbr.shape[1]:
        return EDGE_ROW_FULL
    nbr[i, deg[i]] = j
    nbr[j, deg[j]] = i
    deg[i] += 1
    deg[j] += 1
    return EDGE_ADDED


@njit(cache=True)
def blend_q_kernel(q: np.ndarray, unit: int, best: int, right: float, left: float) -> float:
    # section 3.2: Q(i, a) = (Q(i,l) + right Q(i,l+1) + left Q(i,l−1)) / (1 + right + left), or Q(i, l)
    # for a discrete action (right = left = 0)
    q_sa = q[unit, best]
    if right == 0.0 and left == 0.0:
        return q_sa
    if right != 0.0:
        q_sa += right * q[unit, best + 1]
    if left != 0.0:
        q_sa += left * q[unit, best - 1]
    return q_sa / (1.0 + right + left)


@njit(cache=True)
def blend_action_kernel(actions: np.ndarray, best: int, right: float, left: float) -> float:
    # section 3.2: a = a_l + right (a_{l+1} − a_l) + left (a_{l−1} − a_l)
    a = actions[best]
    if right != 0.0:
        a += right * (actions[best + 1] - actions[best])
    if left != 0.0:
        a += left * (actions[best - 1] - actions[best])
    return a


@njit(cache=True)
def trace_td_kernel(
    q: np.ndarray,
    e: np.ndarray,
    active: np.ndarray,
    n_decay: int,
    n_update: int,
    unit: int,
    best: int,
    right: float,
    left: float,
    decay: float,  # λγ
    alpha: float,  # α
    target: float,
) -> float:
    # δ = target − Q(i, a), target = z + γ Q(i', a') (3.1, 3.2) or z − ρ + Q(i', a') (3.3), with Q(i, a)
    # the section-3.2 blend for a continuous action;
    # 6.1: e × λγ on the units active before this step, then the current pair's replacing trace(s);
    # 6.2: ΔQ(j, ϱ) = α δ e(j, ϱ) on every active unit. Returns δ.
    delta = target - blend_q_kernel(q, unit, best, right, left)
    for a in range(n_decay):
        i = active[a]
        for m in range(e.shape[1]):
            e[i, m] *= decay
    if right != 0.0 or left != 0.0:
        norm = 1.0 + right + left
        e[unit, best] = 1.0 / norm
        if right != 0.0:
            e[unit, best + 1] = right / norm
        if left != 0.0:
            e[unit, best - 1] = left / norm
    else:
        e[unit, best] = 1.0
    step = alpha * delta
    for a in range(n_update):
        i = active[a]
        for m in range(q.shape[1]):
            q[i, m] += step * e[i, m]
    return delta


@njit(cache=True)
def select_kernel(q: np.ndarray, unit: int, continuous: bool) -> tuple[int, float, float, float]:
    # step 5 at a unit, with the same operations as continuous_selection/blended_q (or the greedy
    # discrete action): (l, right, left, Q(i', a'))
    n_actions = q.shape[1]
    best = 0  # l
    q_best = q[unit, 0]
    for m in range(1, n_actions):
        if q[unit, m] > q_best:  # the first maximum: the lowest index on ties
            best = m
            q_best = q[unit, m]
    right = 0.0
    left = 0.0
    if continuous:
        if best > 0:
            d = q_best - q[unit, best - 1]
            left = 1.0 / (2.0 + d * d)  # left = 1 / (2 + (Q(i,l) − Q(i,l−1))²)
        if best < n_actions - 1:
            d = q_best - q[unit, best + 1]
            right = 1.0 / (2.0 + d * d)  # right = 1 / (2 + (Q(i,l) − Q(i,l+1))²)
    return best, right, left, blend_q_kernel(q, unit, best, right, left)  # Q(i', a')


@njit(cache=True)
def inside_step_kernel(
    pos_t: np.ndarray,
    scratch: np.ndarray,
    sqnorm: np.ndarray,
    n_units: int,
    nbr: np.ndarray,
    deg: np.ndarray,
    receptive_field: float,  # k_r
    nearest_rate: float,  # δ
    neighbor_rate: float,  # δ_r
    q: np.ndarray,
    e: np.ndarray,
    x: np.ndarray,
    active: np.ndarray,
    n_active: int,
    unit: int,
    best: int,
    right: float,
    left: float,
    decay: float,  # λγ
    alpha: float,  # α
    reward: float,  # z
    gamma: float,  # γ
    rho: float,  # ρ
    average: bool,
    continuous: bool,
    actions: np.ndarray,
) -> tuple[int, float, int, int, float, float, bool, float]:
    # One step when x' falls inside b1's receptive field (no insertion) and the selection is greedy, in
    # the general path's order: steps 3-4 (b', ‖x' − w_b'‖ and b''), rule 1D (edges do not touch Q),
    # step 5 (the greedy or continuous selection at b1), step 6 (trace_td_kernel) and rule 2's moves.
    # Returns (status, δ, b', l', right', left', edge added, a'): status STEP_NEEDS_GENERAL_PATH or
    # STEP_GROW_DEGREE change nothing (see their definitions).
    if n_units == 0:
        return STEP_NEEDS_GENERAL_PATH, 0.0, -1, 0, 0.0, 0.0, False, 0.0
    b1, dist, b2 = nearest_two_kernel(pos_t, n_units, x, scratch)
    if b1 < 0 or not dist <= receptive_field:
        return STEP_NEEDS_GENERAL_PATH, 0.0, b1, 0, 0.0, 0.0, False, 0.0
    if b2 < 0:
        b2 = b1  # a one-unit map: b' = b'' (section 2.2)
    added = add_edge_kernel(nbr, deg, b1, b2)  # rule 1D: create the edge b'–b'' if absent
    if added == EDGE_ROW_FULL:
        return STEP_GROW_DEGREE, 0.0, b1, 0, 0.0, 0.0, False, 0.0
    best_next, right_next, left_next, q_next = select_kernel(q, b1, continuous)
    # TD target: discounted z + γ Q(i', a') (3.1, 3.2); average reward z − ρ + Q(i', a') (3.3)
    target = reward - rho + q_next if average else reward + gamma * q_next
    delta = trace_td_kernel(q, e, active, n_active, n_active, unit, best, right, left, decay, alpha, target)
    # rule 2 (section 2.2): Δw_b' = δ (x' − w_b'), Δw_r = δ_r (x' − w_r), the neighbours in any order
    move_kernel(pos_t.T, sqnorm, b1, nbr[b1, : deg[b1]], x, nearest_rate, neighbor_rate)
    # step 8's action a' (section 3.2's blend)
    a = blend_action_kernel(actions, best_next, right_next, left_next)
    return STEP_DONE, delta, b1, best_next, right_next, left_next, added == EDGE_ADDED, a


@njit(cache=True)
def prune_kernel(e: np.ndarray, active: np.ndarray, n: int, cutoff: float) -> int:
    # Drop the active units whose largest trace is at most the cutoff (their traces set to exactly 0),
    # keeping the others' order at the front of ``active``; returns how many are kept. A NaN trace keeps
    # its unit (as numpy's max, which propagates NaN).
    k = 0
    for a in range(n):
        i = active[a]
        mx = e[i, 0]
        for m in range(1, e.shape[1]):
            v = e[i, m]
            if v != v or mx != mx:
                mx = np.nan
                break
            if v > mx:
                mx = v
        if mx <= cutoff:
            for m in range(e.shape[1]):
                e[i, m] = 0.0
        else:
            active[k] = i
            k += 1
    return k
