"""``failure_field`` (beyond the paper): smaller receptive fields for the units made at failure states.

Step 4 of section 2.3 inserts a unit from the reflex at every failure state, with the receptive field k_r
that every unit has (section 2.1). On the wall-following robot about 80% of the tuned map's units are made
at failure states (the lane's edges), they classify about half of the deployed robot's steps, and on those
steps it goes straight 10-12% of the time against 59-69% on the others
(``benchmarks/results/learner/diagnose-8*.md``); without them it fails about ten times as often
(``screen-9.md``). With ϕ < 1 a unit made at a failure state has the receptive field ϕ k_r: it keeps
classifying the situations near the failure, and a situation farther than ϕ k_r from its centre (and
outside every other field) gets a unit of its own from the reflex, as step 4 inserts one outside every
field. Section 2.2 gives the ITPM its resolution by insertion; this is finer resolution where the TD errors
are the largest (a failure's z), one of the mechanisms issue 20 names. The nearest unit is still found by
Euclidean distance (note 1); only the inside test reads the unit's own radius, in learning and in
``predict`` alike.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sb3_cq.map.limits import InvalidMapStateError

if TYPE_CHECKING:
    from sb3_cq.map.itpm import ITPM

__all__ = ["FieldsMixin"]


class FieldsMixin:
    """The ``failure_field`` calls of ``sb3_cq.learners.td.TDLearner``."""

    if TYPE_CHECKING:  # defined by TDLearner, which this mixin is part of
        itpm: ITPM
        failure_field: float
        made_at_failure: list[bool]

    @property
    def _small_fields(self) -> bool:
        return self.failure_field < 1.0

    def _field_of(self, unit: int) -> float:
        # the receptive field's radius of ``unit``: ϕ k_r for a unit made at a failure state, else k_r
        k_r = self.itpm.receptive_field
        return self.failure_field * k_r if self.made_at_failure[unit] else k_r

    def _note_unit(self, at_failure: bool) -> None:
        # a unit was just inserted (step 4): remember whether at a failure state
        if self._small_fields:
            self.made_at_failure.append(bool(at_failure))

    def _fields_inside(self, idx: np.ndarray, dist: np.ndarray) -> np.ndarray:
        # predict's inside test with each nearest unit's own radius
        flags = np.array([*self.made_at_failure, False], dtype=bool)  # idx -1 (empty map) reads the last
        radius = np.where(flags[idx], self.failure_field, 1.0) * self.itpm.receptive_field
        return (idx >= 0) & (dist <= radius)

    def _fields_state(self) -> dict[str, Any]:
        return {"made_at_failure": np.array(self.made_at_failure, dtype=bool)} if self._small_fields else {}

    def _check_fields(self, state: dict[str, Any], n: int) -> None:
        # failure_field < 1 (then required; else refused): which of the n units were made at failure states
        value = state.get("made_at_failure")
        if value is None:
            return
        if not isinstance(value, np.ndarray) or value.dtype != np.bool_ or value.shape != (n,):
            raise InvalidMapStateError(
                f"entry 'made_at_failure': expected a bool array of shape {(n,)} (one flag per unit)"
            )

    def _restore_fields(self, state: dict[str, Any]) -> None:
        if "made_at_failure" in state:
            self.made_at_failure = state["made_at_failure"].tolist()
