"""Step 5 of section 2.3 on the unit that classifies x' (no smoothing, advice or reflex column): the paper's
selection (the section-3.2 blend in continuous mode, 3.1's ε-greedy in discrete mode) and, with the count
bonus c > 0 (``exploration_bonus``, beyond the paper), the selection by Q + c / √(1 + N). Moved from
``sb3_cq.learners.td`` unchanged when that file reached 600 lines.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sb3_cq.learners.parts import LearnerParts
from sb3_cq.learners.selection import blended_q, continuous_selection, discrete_selection
from sb3_cq.map.kernels import Pair, optimistic_select_kernel

__all__ = ["UnitSelectionMixin"]


class UnitSelectionMixin(LearnerParts):
    """The plain step-5 calls of ``sb3_cq.learners.td.TDLearner``."""

    if TYPE_CHECKING:  # defined by TDLearner, which this mixin is part of
        exploration_bonus: float

    def _select(self, unit: int) -> tuple[Pair, bool, float]:
        # step 5: the next pair from the Q-values of the unit that classifies x', whether it is greedy, and
        # Q(i', a')
        if self.exploration_bonus > 0.0:
            return self._select_optimistic(unit)
        q = self.itpm.q_values[unit].tolist()
        if self.continuous:
            best, right, left = continuous_selection(q, self.blend_scale)
            value = blended_q(q, best, right, left) if right or left else q[best]
            return Pair(unit, best, right, left), True, value
        best, greedy = discrete_selection(q, self.exploration_rate, self.rng)
        return Pair(unit, best, 0.0, 0.0), greedy, q[best]

    def _select_optimistic(self, unit: int) -> tuple[Pair, bool, float]:
        # _select with the count bonus c > 0 (beyond the paper): the selection by Q + c / √(1 + N) (the
        # compiled step's formula), then, in discrete mode, ε-greedy around it as discrete_selection draws;
        # the visit N(i', l') is counted
        arrays = self.itpm.arrays
        plain, value, greedy = optimistic_select_kernel(
            arrays.q, arrays.visits, unit, self.continuous, self.blend_scale, self.exploration_bonus
        )
        pair = Pair(*plain)
        if not self.continuous and self.exploration_rate > 0.0 and self.rng.random() < self.exploration_rate:
            a = int(self.rng.integers(self.n_actions))
            q = arrays.q[unit]
            pair, greedy, value = (
                Pair(unit, a, 0.0, 0.0),
                bool(q[a] == q[: self.n_actions].max()),
                float(q[a]),
            )
        arrays.visits[unit, pair.best] += 1.0
        return pair, bool(greedy), float(value)
