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

``predict_failure_field`` ϕ_p sets that radius, ϕ_p k_r, for ``predict`` alone: learning keeps ϕ (with
ϕ = 1 it is the paper's, bit for bit, so the units made at failure states keep the robot as safe while it
learns), and the deployed robot is classified by a unit made at a failure state only within ϕ_p k_r of it;
farther, and outside every other field, the reflex acts, as the paper's ``predict`` does outside the map.
Why: those units are both what keeps the robot safe while it learns (without them it fails about ten
times as often, round 9) and what makes the deployed robot steer (straight on 10-12% of the steps they
classify, ``diagnose-8*.md``); a smaller ϕ in learning steered less but failed more while learning
(``screen-10.md``). ϕ_p asks whether their reach can be cut where it costs no failure while learning: at
deployment only. The flags are recorded whenever ϕ or ϕ_p is below 1.
"""

from __future__ import annotations

import numpy as np

__all__ = ["field_radius", "inside_fields"]


def field_radius(flags: list[bool], unit: int, phi: float, k_r: float) -> float:
    """The receptive field's radius of ``unit``: ϕ k_r for a unit made at a failure state, else k_r.

    :param flags: made at a failure state, one flag per unit in insertion order (empty while ϕ = ϕ_p = 1)
    :param unit: the unit (-1 or beyond the flags: k_r)
    :param phi: ϕ in (0, 1]
    :param k_r: the receptive field of every other unit
    """
    return phi * k_r if 0 <= unit < len(flags) and flags[unit] else k_r


def inside_fields(flags: list[bool], idx: np.ndarray, dist: np.ndarray, phi: float, k_r: float) -> np.ndarray:
    """``predict``'s inside test: whether each x lies within the field (``field_radius``) of its nearest unit
    ``idx`` at the distance ``dist``; False where the map is empty (idx -1)."""
    if not any(flags):  # no unit made at a failure state (ϕ = ϕ_p = 1 keeps no flags): every field k_r
        return (idx >= 0) & (dist <= k_r)
    radius = np.array([field_radius(flags, int(unit), phi, k_r) for unit in idx.tolist()])
    return (idx >= 0) & (dist <= radius)
