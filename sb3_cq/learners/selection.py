"""Action selection of Millán, Posenato & Dedieu (2002): ε-greedy (section 3.1), the continuous blend (3.2).

Thin Python entry points to the compiled formulas of ``sb3_cq.map.kernels`` (``select_kernel``,
``blend_q_kernel``, ``blend_action_kernel``), so that each formula is written once and the learner's Python
path computes exactly what its compiled step computes. They accept any sequence of floats (a list, a numpy
row) and return Python numbers.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sb3_cq.map.kernels import blend_action_kernel, blend_q_kernel, select_kernel

__all__ = ["blended_action", "blended_q", "continuous_selection", "discrete_selection", "greedy_index"]

# what the entry points accept: a sequence of floats or a 1-D numpy array
FloatRow = Sequence[float] | np.ndarray


def _row(q: FloatRow) -> np.ndarray:
    # Q(i, ·) as the (1, M) float64 array the kernels read (no copy for a float64 row)
    return np.asarray(q, dtype=np.float64).reshape(1, -1)


def greedy_index(q: FloatRow) -> int:
    """argmax_ϱ Q(i, ϱ), ties to the lowest index (the greedy discrete action)."""
    return select_kernel(_row(q), 0, False, 1.0)[0][1]


def continuous_selection(q: FloatRow, blend_scale: float = 1.0) -> tuple[int, float, float]:
    """
    Section 3.2: the best discrete action l and the weights of its two neighbours.

    left = κ / (2 + (Q(i,l) − Q(i,l−1))²) (0 when l = 0), right = κ / (2 + (Q(i,l) − Q(i,l+1))²)
    (0 when l = M−1), with κ = 1 in the paper. Ties in argmax go to the lowest index.

    :param q: Q(i, ·) of the nearest unit, length M.
    :param blend_scale: κ in [0, 1]: how far the action may move from a_l toward its neighbours (the paper:
        1, at most half a step; 0: the discrete action a_l).
    :return: (l, right, left).
    """
    (_, best, right, left), _ = select_kernel(_row(q), 0, True, blend_scale)
    return best, right, left


def blended_action(actions: FloatRow, best: int, right: float, left: float) -> float:
    """Section 3.2: a = a_l + right (a_{l+1} − a_l) + left (a_{l−1} − a_l)."""
    return blend_action_kernel(np.asarray(actions, dtype=np.float64), (0, best, right, left))


def blended_q(q: FloatRow, best: int, right: float, left: float) -> float:
    """Section 3.2: Q(i, a) = (Q(i,l) + right Q(i,l+1) + left Q(i,l−1)) / (1 + right + left)."""
    return blend_q_kernel(_row(q), (0, best, right, left))


def discrete_selection(q: FloatRow, exploration_rate: float, rng: np.random.Generator) -> tuple[int, bool]:
    """
    Section 3.1: ε-greedy over Q(i, ·); ties in argmax go to the lowest index.

    The RNG is only drawn from when ε > 0, so ε = 0 is deterministic and uses no randomness.

    :return: (action index, greedy), greedy meaning Q(i, a) = max_ϱ Q(i, ϱ) (used by R-learning, 3.3).
    """
    best = greedy_index(q)
    if exploration_rate > 0.0 and rng.random() < exploration_rate:
        a = int(rng.integers(len(q)))
        return a, q[a] == q[best]
    return best, True
