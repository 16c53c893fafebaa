"""Experience replay of recent transitions through the current map (Lin 1992), an opt-in learner option.

Beyond the paper (``ContinuousActionQ(replay_size=K, replay_updates=n)``; K = n = 0, the default, is the
paper's learner, bit for bit). Each robot keeps its last K transitions (x, a, z, x', terminal) in a ring
buffer (``ReplayBuffer``); after every real learning step the learner replays n of them, drawn uniformly
with replacement by its own RNG, each as a one-step update of the Q-values at the unit that classifies x
in the map as it is now (Lin, "Self-improving reactive agents based on reinforcement learning, planning
and teaching", Machine Learning 8, 1992, section 4.2: experience replay):

    δ = target − Q(b, a),  target = z + γ Q(b', a*)  (discounted, 3.1-3.2)  or  z − ρ + Q(b', a*)  (3.3)
    ΔQ(b, ϱ) = α δ e_a(ϱ)

with b the nearest unit of x, b' the nearest unit of x', a* the greedy selection at b' (step 5: the
argmax in discrete mode, Q-learning's max as in Lin 1992; in continuous mode the section-3.2 blend of the
greedy action, the value the on-line target Q(i', a') has at a greedy step), target z alone after a true
terminal state, and e_a the replacing trace of the stored action a alone (1 on a discrete action; the
section-3.2 weights 1/N, right/N, left/N, N = 1 + right + left, on a blended one): the paper's rule 6.2
with λ = 0. Q(b, a) is the section-3.2 blend for a blended action.

What a replay does not touch, and why: it moves no unit (rule 2), makes or removes no edge (rules 1A-1D)
and inserts no unit (step 4), because the map's self-organisation follows the distribution of the
situations the robot meets and a replayed x was already met; it leaves every eligibility trace as it is
(the traces describe the real trajectory, which the next real step continues); it does not change ρ or β
(R-learning's ρ estimates the average reward per real step of the greedy policy, section 3.3: replayed
rewards would count the same steps several times). A replay whose x now lies outside its nearest unit's
receptive field is skipped (there the reflex acts, not the map), as is a draw from an empty buffer.

Cost per real step: n draws and at most 2n nearest-unit searches (``replay_kernel``, one compiled call).

The buffer is saved with the model (``buffer_state`` / ``check_buffer_state`` / ``restore_buffer``), so a
model saved and loaded learns on exactly as one that was not saved.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from sb3_cq.map.kernels import (
    COUNT_UNITS,
    MapArrays,
    TDRule,
    blend_q_kernel,
    nearest_two_kernel,
    select_kernel,
)

__all__ = [
    "MAX_REPLAY_SIZE",
    "MAX_REPLAY_UPDATES",
    "ReplayBuffer",
    "buffer_keys",
    "buffer_state",
    "check_buffer_state",
    "replay_kernel",
    "restore_buffer",
]

MAX_REPLAY_SIZE = 2**20  # transitions a robot's buffer may hold (K; a bound on what a model file may ask for)
MAX_REPLAY_UPDATES = 1024  # replays after each real step (n)

# the columns of ReplayBuffer.ints
_BEST = 0  # l, the stored action's discrete action
_TERMINAL = 1  # 1: x' was a true terminal state (target z alone)


class ReplayBuffer:
    """One robot's last ``capacity`` transitions (x, a, z, x', terminal), x and x' in the map's space.

    ``floats`` row: x (D), x' (D), right, left, z; ``ints`` row: l, terminal. The rows ``[0, size)`` are
    filled; the next transition is written at ``head`` (the oldest once the buffer is full). ``last`` is
    the robot's current situation x (set at the start of an episode and after each step).

    :param capacity: K, the transitions kept.
    :param obs_dim: D.
    """

    def __init__(self, capacity: int, obs_dim: int) -> None:
        self.capacity = int(capacity)
        self.obs_dim = int(obs_dim)
        self.floats = np.zeros((self.capacity, 2 * self.obs_dim + 3), dtype=np.float64)
        self.ints = np.zeros((self.capacity, 2), dtype=np.int64)
        self.head = 0
        self.size = 0
        self.last = np.zeros(self.obs_dim, dtype=np.float64)
        self.has_last = False

    def begin(self, x: np.ndarray) -> None:
        """x is the robot's current situation (the first of an episode)."""
        self.last[:] = x
        self.has_last = True

    def record(
        self, best: int, weights: tuple[float, float], reward: float, x_next: np.ndarray | None
    ) -> None:
        """Store the transition from ``last`` with the action (l, (right, left)) and reward z to ``x_next``
        (None: a true terminal state); ``x_next`` becomes the current situation."""
        if not self.has_last:
            return
        d, row = self.obs_dim, self.floats[self.head]
        row[:d] = self.last
        if x_next is None:
            row[d : 2 * d] = 0.0
            self.has_last = False
        else:
            row[d : 2 * d] = x_next
            self.last[:] = x_next
        row[2 * d], row[2 * d + 1], row[2 * d + 2] = weights[0], weights[1], reward
        self.ints[self.head, _BEST], self.ints[self.head, _TERMINAL] = best, x_next is None
        self.head = (self.head + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def learn(
        self, transition: tuple[int, float, float, float], x_next: np.ndarray | None, rng: Any, n: int,
        itpm: Any, td: tuple, rates: tuple[float, float],
    ) -> None:  # fmt: skip
        """After a real step: store it (``transition`` = (l, right, left, z), x' in the map's space or None
        at a true terminal state), then replay n stored transitions drawn uniformly with replacement by the
        learner's RNG ``rng`` (``replay_kernel`` on the map ``itpm`` with the learner's ``TDRule`` ``td`` and
        ``rates`` = (α, ρ)), on Q only."""
        best, right, left, reward = transition
        self.record(best, (right, left), reward, x_next)
        if self.size:
            picks = rng.integers(self.size, size=n)
            replay_kernel(tuple(itpm.arrays), td, itpm.receptive_field, self.floats, self.ints, picks, *rates)


@njit(cache=True)
def replay_kernel(
    arrays: tuple,
    td: tuple,
    receptive_field: float,
    floats: np.ndarray,
    ints: np.ndarray,
    picks: np.ndarray,
    alpha: float,  # α
    rho: float,  # ρ
) -> int:
    # the one-step replays of the module docstring, one per row of ``picks``, in order, on the map's Q-values
    # only (no move, no edge, no unit, no trace, no ρ); returns how many were applied
    m = MapArrays(*arrays)
    t = TDRule(*td)
    n_units = m.counts[COUNT_UNITS]
    if n_units == 0:
        return 0
    d = (floats.shape[1] - 3) // 2
    done = 0
    for r in range(picks.shape[0]):
        k = picks[r]
        row = floats[k]
        b, dist, _ = nearest_two_kernel(m.positions_t, n_units, row[:d], m.scratch)
        if b < 0 or not dist <= receptive_field:  # outside every field the reflex acts, not the map
            continue
        q_next = 0.0
        if ints[k, _TERMINAL] == 0:
            b_next, _, _ = nearest_two_kernel(m.positions_t, n_units, row[d : 2 * d], m.scratch)
            _, q_next = select_kernel(m.q, b_next, t.continuous, t.blend_scale)  # Q(b', a*), step 5
        # target: discounted z + γ Q(b', a*) (3.1, 3.2); average reward z − ρ + Q(b', a*) (3.3)
        reward = row[2 * d + 2]
        target = reward - rho + q_next if t.average else reward + t.gamma * q_next
        best, right, left = ints[k, _BEST], row[2 * d], row[2 * d + 1]
        delta = target - blend_q_kernel(m.q, (b, best, right, left))  # δ = target − Q(b, a)
        # 6.2 with λ = 0: ΔQ = α δ e_a, e_a the stored action's replacing trace (3.2's weights / N)
        step = alpha * delta / (1.0 + right + left)
        m.q[b, best] += step
        if right != 0.0:
            m.q[b, best + 1] += step * right
        if left != 0.0:
            m.q[b, best - 1] += step * left
        done += 1
    return done


# ---------------------------------------------------------------------------- saving and restoring
_PARTS = ("floats", "ints", "cursor", "last")  # a buffer's entries in a learner state, after its prefix


def buffer_keys(prefix: str) -> set[str]:
    """One robot's buffer entries in a learner state (``prefix``: ``replay_`` or ``robot<k>_replay_``)."""
    return {prefix + part for part in _PARTS}


def buffer_state(buffer: ReplayBuffer, prefix: str) -> dict[str, np.ndarray]:
    """A buffer's filled rows, cursor (head, size, has_last) and current situation, as state entries."""
    return {
        prefix + "floats": buffer.floats[: buffer.size].copy(),
        prefix + "ints": buffer.ints[: buffer.size].copy(),
        prefix + "cursor": np.array([buffer.head, buffer.size, int(buffer.has_last)], dtype=np.int64),
        prefix + "last": buffer.last.copy(),
    }


def check_buffer_state(
    state: dict[str, Any], prefix: str, shape: tuple[int, int, int], max_abs: float
) -> None:
    """Check one buffer's entries (``buffer_state``) without changing anything.

    :param shape: (K, D, M) of the learner that will restore it.
    :param max_abs: The bound on every stored number (the map's ``MAX_ABS_VALUE``).
    :raises ValueError: naming the entry and what was expected
    """
    capacity, d, m = shape

    def array(part: str, dtype: type, columns: int | None) -> np.ndarray:
        key, value = prefix + part, state[prefix + part]
        ndim = 1 if columns is None else 2
        if not isinstance(value, np.ndarray) or value.dtype != dtype or value.ndim != ndim:
            raise ValueError(
                f"entry {key!r}: expected a {ndim}-D {np.dtype(dtype)} array, got {value!r:.100}"
            )
        if columns is not None and value.shape[1] != columns:
            raise ValueError(f"entry {key!r}: expected {columns} columns, got shape {value.shape}")
        return value

    floats, ints = array("floats", np.float64, 2 * d + 3), array("ints", np.int64, 2)
    cursor, last = array("cursor", np.int64, None), array("last", np.float64, None)
    if cursor.shape != (3,) or last.shape != (d,):
        raise ValueError(f"entries {prefix}cursor/{prefix}last: expected shapes (3,) and ({d},)")
    head, size, has_last = cursor.tolist()
    if not (0 <= size <= capacity and len(floats) == size == len(ints) and has_last in (0, 1)):
        raise ValueError(f"entry {prefix!r}cursor: expected a size in [0, {capacity}] = the rows, got {size}")
    if not (head == size % capacity if size < capacity else 0 <= head < capacity):
        raise ValueError(f"entry {prefix!r}cursor: head {head} does not follow size {size} (K = {capacity})")
    if not (np.abs(floats) <= max_abs).all() or not (np.abs(last) <= max_abs).all():  # NaN fails too
        raise ValueError(
            f"entries {prefix}floats/{prefix}last: expected finite numbers of at most {max_abs:g}"
        )
    best, terminal = ints[:, _BEST], ints[:, _TERMINAL]
    right, left = floats[:, 2 * d], floats[:, 2 * d + 1]
    if (
        not ((best >= 0) & (best < m) & ((terminal == 0) | (terminal == 1))).all()
        or not ((right >= 0) & (right <= 0.5) & (left >= 0) & (left <= 0.5)).all()
        or ((right > 0) & (best >= m - 1)).any()
        or ((left > 0) & (best < 1)).any()
    ):
        raise ValueError(
            f"entries {prefix}ints/{prefix}floats: expected actions in [0, {m}), terminal flags 0 or 1 and"
            " blend weights in [0, 1/2], 0 toward a missing neighbour"
        )


def restore_buffer(buffer: ReplayBuffer, state: dict[str, Any], prefix: str) -> None:
    """Fill ``buffer`` from entries that ``check_buffer_state`` has checked."""
    head, size, has_last = state[prefix + "cursor"].tolist()
    buffer.floats[:] = 0.0
    buffer.ints[:] = 0
    buffer.floats[:size] = state[prefix + "floats"]
    buffer.ints[:size] = state[prefix + "ints"]
    buffer.head, buffer.size, buffer.has_last = head, size, bool(has_last)
    buffer.last[:] = state[prefix + "last"]
