"""What the selection mixins of a TDLearner (``advice``, ``reflex_column``) read from it, declared once.

Annotations for type checkers only: at run time :class:`LearnerParts` is an empty base class, and the
attributes are ``sb3_cq.learners.td.TDLearner``'s own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Callable

    import numpy as np

    from sb3_cq.map.itpm import ITPM

__all__ = ["LearnerParts"]


class LearnerParts:
    """The TDLearner attributes step 5's selection reads (``sb3_cq.learners.td`` defines them)."""

    if TYPE_CHECKING:
        itpm: ITPM
        reflex_index: Callable[[np.ndarray], int] | None  # the reflex's action index at an observation
        continuous: bool  # section 3.2's blend, else 3.1's ε-greedy
        blend_scale: float  # κ
        exploration_rate: float  # ε
        rng: np.random.Generator
        n_actions: int  # M
