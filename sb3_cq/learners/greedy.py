"""``predict``'s greedy actions of a TDLearner (section 3): the nearest unit's, without changing anything.

Every option that changes step 5's selection (``neighbor_smoothing``, ``reflex_advice``, ``reflex_as_action``)
selects here as it does while learning, greedily; the fields are ``predict_failure_field``'s when it is set.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sb3_cq.learners.fields import inside_fields
from sb3_cq.learners.selection import blended_action, continuous_selection, greedy_index

if TYPE_CHECKING:
    from sb3_cq.map.itpm import ITPM

__all__ = ["GreedyMixin"]


class GreedyMixin:
    """``greedy_actions`` of ``sb3_cq.learners.td.TDLearner``."""

    if TYPE_CHECKING:  # defined by TDLearner and its other mixins
        itpm: ITPM
        continuous: bool
        blend_scale: float
        actions: list[float]
        reflex_as_action: bool
        made_at_failure: list[bool]
        _predict_phi: float
        _predict_blend: tuple | None
        _advised: bool
        _actions_arr: np.ndarray

        def _map_input(self, x: np.ndarray) -> np.ndarray: ...
        def _smoothed_action(self, unit: int, x: np.ndarray) -> tuple[int, float]: ...
        def _advised_action(self, unit: int, x_env: np.ndarray) -> tuple[int, float]: ...
        def _select_with_reflex(
            self, unit: int, x_env: np.ndarray, explore: bool = True, q: np.ndarray | None = None
        ) -> Any: ...
        def _smoothed_row(self, nearest: int, second: int, x: np.ndarray, blend: Any = None) -> Any: ...
        def _action_of(self, pair: Any, reflex_choice: int = -1) -> float: ...

    def greedy_actions(
        self, obs: np.ndarray, require_inside: bool = True
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        The greedy action of the nearest unit for each row of obs (n, D), without changing anything.

        :param require_inside: Only act where x is inside the nearest unit's receptive field (else: act
            wherever the map has a unit).
        :return: (action values (n,), action indices (n,), inside (n,) bool: a unit acted; where none did
            (outside every receptive field), the caller must use the reflex, as the paper does).
        """
        xs = self._map_input(np.asarray(obs, dtype=np.float64))
        idx, dist = self.itpm.nearest_batch(xs)
        k_r, phi = self.itpm.receptive_field, self._predict_phi  # a field: k_r, or ϕ_p k_r (failure_field)
        inside = inside_fields(self.made_at_failure, idx, dist, phi, k_r) if require_inside else idx >= 0
        values = np.zeros(len(obs))
        best = np.zeros(len(obs), dtype=np.int64)
        for k in np.flatnonzero(inside).tolist():
            if self._predict_blend is not None and not self.reflex_as_action:  # ς: on Q̃(x, ·), as learning
                best[k], values[k] = self._smoothed_action(int(idx[k]), xs[k])
                continue
            if self._advised:  # reflex_advice: select on Q + Φ(x, ·), as learning does
                best[k], values[k] = self._advised_action(int(idx[k]), obs[k])
                continue
            if self.reflex_as_action:  # over the M actions and R (on Q̃ with smoothing), as learning selects
                row = None
                if self._predict_blend is not None:
                    row = self._smoothed_row(int(idx[k]), -1, xs[k], self._predict_blend)
                chosen = self._select_with_reflex(int(idx[k]), obs[k], explore=False, q=row)
                values[k] = self._action_of(chosen.pair, chosen.reflex_choice)
                best[k] = chosen.reflex_choice if chosen.reflex_choice >= 0 else chosen.pair.best
                continue
            q = self.itpm.q_values[idx[k]].tolist()
            if self.continuous:
                bk, right, left = continuous_selection(q, self.blend_scale)
                values[k] = blended_action(self._actions_arr, bk, right, left)
            else:
                bk = greedy_index(q)
                values[k] = self.actions[bk]
            best[k] = bk
        return values, best, inside
