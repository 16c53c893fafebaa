"""``neighbor_smoothing`` (beyond the paper): the learner's side of Q read as a normalised Gaussian blend over
the nearest unit and its ITPM neighbours (fuzzy Q-learning, Glorennec & Jouffe 1997; normalised RBF networks,
Moody & Darken 1989). The formulas are compiled in ``sb3_cq.map.kernels`` (``neighborhood_kernel``,
``smoothed_select_kernel``, ``smoothed_td_kernel``, ``smooth_step_kernel``) and run by the map; this mixin
gives ``sb3_cq.learners.td.TDLearner`` the calls that use each robot's blends (docs/algorithm.md, "Options
beyond the paper").
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sb3_cq.learners.selection import discrete_selection
from sb3_cq.map.kernels import Pair, new_blend

if TYPE_CHECKING:
    from sb3_cq.learners.robot import Robot
    from sb3_cq.map.itpm import ITPM, InsideStep

__all__ = ["SmoothingMixin"]


class SmoothingMixin:
    """The ``neighbor_smoothing`` calls of ``sb3_cq.learners.td.TDLearner``."""

    if TYPE_CHECKING:  # defined by TDLearner, which this mixin is part of
        itpm: ITPM
        robot: Robot
        neighbor_smoothing: float
        continuous: bool
        blend_scale: float
        exploration_rate: float
        rng: np.random.Generator
        learning_rate: float
        rho: float
        td_rule: Any
        _td: tuple
        _predict_blend: tuple | None

        def _action_of(self, pair: Pair) -> float: ...

    def _robot_blends(self, n_actions: int) -> tuple[tuple, tuple]:
        # a robot's two blends (the current pair's, the one written for the next), as the kernels' tuples
        return tuple(new_blend(n_actions)), tuple(new_blend(n_actions))

    def _select_smoothed(self, nearest: int, second: int, x: np.ndarray) -> tuple[Pair, bool, float]:
        # step 5 on Q̃(x', ·) = Σ_j w_j Q(j, ·) over b' and its neighbours, written into the robot's next
        # blend. Rule 1D's edge b'–b'' is made first, as the compiled step makes it (in the paper edges never
        # touch Q, so the order did not matter; here b'' joins the blend): self_organize then finds it in
        # place. Discrete mode: ε-greedy over Q̃(x', ·) (3.1); continuous: the section-3.2 blend of Q̃(x', ·)
        # (Q̃(x', a') its blended value)
        itpm, blend = self.itpm, self.robot.next_blend
        assert blend is not None
        itpm.add_edge(nearest, second)
        itpm.neighborhood(nearest, x, self.neighbor_smoothing, blend)
        pair, value = itpm.smoothed_select(blend, self.continuous, self.blend_scale)
        if self.continuous:
            return pair, True, value
        row = blend[3][0].tolist()  # Q̃(x', ·), left in the blend by smoothed_select
        best, greedy = discrete_selection(row, self.exploration_rate, self.rng)
        return Pair(nearest, best, 0.0, 0.0), greedy, row[best]

    def _alone(self, unit: int) -> None:
        # a unit just inserted from the reflex acts alone: the next blend is u with w_u = 1 (the paper)
        if self.robot.next_blend is not None:
            units, weights, size, _ = self.robot.next_blend
            units[0], weights[0], size[0] = unit, 1.0, 1

    def _step_inside_smoothed(self, pair: Pair, x: np.ndarray, n_decay: int, reward: float) -> InsideStep:
        # the compiled common step with the robot's blends (sb3_cq.map.kernels.smooth_step_kernel)
        robot = self.robot
        step = (reward, self.learning_rate, self.rho, self.neighbor_smoothing)
        blends = (robot.blend, robot.next_blend)
        return self.itpm.step_inside(self._td, pair, x, robot.active_buf, n_decay, step, blends)

    def _td_update_smoothed(self, n_decay: int, pair: Pair, target: float) -> float:
        # step 6 through the pair's blend: δ = target − Q̃(x, a), ΔQ(j, ϱ) = α δ w_j c_ϱ
        robot = self.robot
        assert robot.blend is not None
        rates = (self.td_rule.decay, self.learning_rate)
        counts = (n_decay, len(robot.active))
        return self.itpm.td_update_smoothed(robot.active_buf, counts, pair, robot.blend, rates, target)

    def _smoothed_action(self, unit: int, x: np.ndarray) -> tuple[int, float]:
        # predict's selection on Q̃(x, ·), as learning selects (a scratch blend: nothing changes)
        blend = self._predict_blend
        assert blend is not None
        self.itpm.neighborhood(unit, x, self.neighbor_smoothing, blend)
        pair, _ = self.itpm.smoothed_select(blend, self.continuous, self.blend_scale)
        return pair.best, self._action_of(pair)
