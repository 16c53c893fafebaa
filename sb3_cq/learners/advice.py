"""``reflex_advice`` (beyond the paper): the reflex's action where the robot is, favoured by look-ahead
advice.

Look-ahead advice (Wiewiora, Cottrell & Elkan 2003, "Principled methods for advising reinforcement learning
agents", ICML; the state-action form of the potential-based shaping of Ng, Harada & Russell 1999) with the
potential Φ(x, ϱ) = ω when ϱ is the reflex's action at the situation x, else 0:

- selection (step 5 of section 2.3: ε-greedy, 3.1, or the section-3.2 blend) reads the advised values
  Q⁺(x, ϱ) = Q(i, ϱ) + Φ(x, ϱ) of the unit i that classifies x, in place of Q(i, ϱ);
- TD (step 6) learns from the shaped error δ = z + F + γ Q(i', a') − Q(i, a), F = γ Φ(x', a') − Φ(x, a)
  (R-learning, 3.3: z − ρ + F + Q(i', a') − Q(i, a), F = Φ(x', a') − Φ(x, a)). In continuous mode Φ(x, a) is
  the section-3.2 blend of Φ(x, ·) with the pair's weights, as Q(i, a) is the blend of Q(i, ·).

Q then learns Q* − Φ, and the greedy policy on Q + Φ is the one TD would reach without advice (Wiewiora et
al., theorem 2): the advice changes what is tried first, not what is learnt. Where the map knows nothing
better the robot acts as the reflex acts in the very situation it is in (not as the reflex acted at the
unit's centre, which is what a unit's Q-values hold for its whole receptive field); TD overrides the reflex
where its Q-values have learnt a margin of ω. docs/algorithm.md, "Options beyond the paper".
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sb3_cq.learners.parts import LearnerParts
from sb3_cq.learners.selection import blended_action, blended_q, continuous_selection, discrete_selection
from sb3_cq.map.kernels import Pair

if TYPE_CHECKING:
    from sb3_cq.learners.robot import Robot

__all__ = ["AdviceMixin", "Advised"]


class Advised(NamedTuple):
    """Step 5 on the advised values Q⁺(x', ·) = Q(i', ·) + Φ(x', ·)."""

    pair: Pair  # (i', a')
    greedy: bool  # a' maximises Q⁺(x', ·)
    q_value: float  # Q⁺(x', a') (the blend of Q⁺(x', ·) in continuous mode)
    advice: float  # Φ(x', a') (the blend of Φ(x', ·) in continuous mode)


class AdviceMixin(LearnerParts):
    """The ``reflex_advice`` calls of ``sb3_cq.learners.td.TDLearner``."""

    if TYPE_CHECKING:  # defined by TDLearner, which this mixin is part of
        robot: Robot
        reflex_advice: float
        _actions_arr: np.ndarray

    def _advice_row(self, x_env: np.ndarray) -> np.ndarray:
        # Φ(x, ·): ω at the reflex's action in the situation x (as the env returned it), 0 elsewhere
        assert self.reflex_index is not None  # ContinuousActionQ refuses reflex_advice without a reflex
        phi = np.zeros(self.n_actions)
        phi[int(self.reflex_index(x_env))] = self.reflex_advice
        return phi

    def _select_advised(self, unit: int, x_env: np.ndarray, explore: bool = True) -> Advised:
        # step 5 on Q⁺(x', ·) = Q(i', ·) + Φ(x', ·): the section-3.2 blend (continuous) or ε-greedy (3.1);
        # explore=False: the greedy action (predict)
        phi = self._advice_row(x_env)
        advised = self.itpm.q_values[unit] + phi
        if self.continuous:
            best, right, left = continuous_selection(advised, self.blend_scale)
            pair = Pair(unit, best, right, left)
            if right or left:
                value, advice = blended_q(advised, best, right, left), blended_q(phi, best, right, left)
                return Advised(pair, True, value, advice)
            return Advised(pair, True, float(advised[best]), float(phi[best]))
        rate = self.exploration_rate if explore else 0.0
        best, greedy = discrete_selection(advised, rate, self.rng)
        return Advised(Pair(unit, best, 0.0, 0.0), bool(greedy), float(advised[best]), float(phi[best]))

    def _advised_action(self, unit: int, x_env: np.ndarray) -> tuple[int, float]:
        # predict's greedy action on Q⁺(x, ·) at unit i: (l, a in the units of the actions)
        pair = self._select_advised(unit, x_env, explore=False).pair
        if self.continuous:
            return pair.best, blended_action(self._actions_arr, pair.best, pair.right, pair.left)
        return pair.best, float(self._actions_arr[pair.best])
