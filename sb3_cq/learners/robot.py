"""One robot's state on a (possibly shared) map, and what a learning step perceives (section 2.3).

``TDLearner`` (``sb3_cq.learners.td``) keeps one :class:`Robot` per environment and switches between them
(``use_robot``); :class:`Perception` names steps 3-5 for a situation x'.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from sb3_cq.learners.replay import ReplayBuffer
from sb3_cq.map.kernels import NO_PAIR, Pair

__all__ = ["NonFiniteObservationError", "Perception", "Robot"]


class NonFiniteObservationError(ValueError):
    """An observation given to the learner contains NaN or inf, or values beyond ±MAX_ABS_VALUE where a unit
    would be made (no unit, Q-value, trace or edge was changed; the current unit may have joined the robot's
    active set)."""


@dataclass
class Robot:
    """One robot's learning state on a (possibly shared) map: its current pair (i, a), whether a was greedy,
    a's value, and its eligibility traces (section 3) with the units whose traces are not all zero."""

    pair: Pair = NO_PAIR  # (i, a); unit -1: no current situation
    greedy: bool = True  # a was greedy (R-learning updates ρ after greedy steps only, 3.3)
    action_value: float = 0.0  # a, in the units of the actions
    active: list[int] = field(default_factory=list)  # units whose trace row is not all zero
    active_set: set[int] = field(default_factory=set)  # the same units
    active_buf: np.ndarray = field(default_factory=lambda: np.zeros(64, dtype=np.int64))  # the same, first
    since_prune: int = 0  # steps since the traces under the cutoff were last dropped
    traces: np.ndarray | None = None  # e(i, ϱ) while another robot is stepped (else the map holds them)
    replay: ReplayBuffer | None = None  # its last transitions (replay_size > 0, sb3_cq.learners.replay)
    # neighbor_smoothing (else None): the sb3_cq.map.kernels.Blend of the pair (i, a) and the one being
    # written for (i', a'), as the plain tuples the kernels take
    blend: tuple | None = None
    next_blend: tuple | None = None
    advice: float = 0.0  # reflex_advice (else 0): Φ(x, a) of the current pair (sb3_cq.learners.advice)
    reflex_choice: int = -1  # reflex_as_action: the reflex's action index when the pair is R (else -1)

    def blend_units(self) -> list[int]:
        """The units the current pair's Q is read from (neighbor_smoothing; else none)."""
        if self.blend is None:
            return []
        units, _, size, _ = self.blend
        return units[: size[0]].tolist()

    def advance_blend(self) -> None:
        """Step 8 for the blends: the one written for (i', a') becomes the current pair's."""
        self.blend, self.next_blend = self.next_blend, self.blend

    def activate(self, unit: int) -> None:
        """Add ``unit`` to the active units (it now has a non-zero trace)."""
        if unit not in self.active_set:
            self.active_set.add(unit)
            self.active.append(unit)
            k = len(self.active)
            if k > len(self.active_buf):
                self.active_buf = np.concatenate([self.active_buf, np.zeros_like(self.active_buf)])
            self.active_buf[k - 1] = unit

    def set_active(self, units: list[int]) -> None:
        """Make ``units`` the active units."""
        self.active = units
        self.active_set = set(units)
        if len(units) > len(self.active_buf):
            self.active_buf = np.zeros(2 * len(units), dtype=np.int64)
        self.active_buf[: len(units)] = units


class Perception(NamedTuple):
    """Steps 3-5 of section 2.3 for a situation x': the pair (i', a') that classifies it, and what the
    self-organising rules of section 2.2 need."""

    pair: Pair  # (i', a'): u or b', and the selected action
    greedy: bool  # a' was greedy
    q_value: float  # Q(i', a')
    nearest: int  # b', before any insertion (-1 with an empty map)
    second: int  # b''
    new_unit: int  # u, or -1 when no unit was inserted
    advice: float = 0.0  # reflex_advice (else 0): Φ(x', a'), sb3_cq.learners.advice
    reflex_choice: int = -1  # reflex_as_action: the reflex's action index at x' when a' is R (else -1)
