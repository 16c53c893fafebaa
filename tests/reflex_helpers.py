"""A reflex that can change its mind, and a one-unit model built on it: the ``predict`` tests of the options
that read the reflex where the robot is (``reflex_advice``, ``reflex_as_action``)."""

from __future__ import annotations

import numpy as np
import wallfollow  # noqa: F401  (registers the env ids)

from sb3_cq import ContinuousActionQ


class SwitchingReflex:
    """A reflex of WallFollowingDiscrete-v1 that takes action 2, or action 3 once ``turn`` is set."""

    turn = False

    def __call__(self, obs: np.ndarray) -> int:
        return 3 if self.turn else 2


def one_unit_model(row: list[float], **options) -> tuple[ContinuousActionQ, SwitchingReflex, np.ndarray]:
    """A discrete model on WallFollowingDiscrete-v1 with ``options`` whose only unit, made at ``obs`` where
    the reflex goes straight, has the Q-values ``row``: (model, its reflex, obs)."""
    obs = np.full(16, 0.3, dtype=np.float32)
    model = ContinuousActionQ(
        "ITPMPolicy", "WallFollowingDiscrete-v1", action_mode="discrete", seed=0, **options
    )
    reflex = SwitchingReflex()
    model.policy.set_reflex(reflex)
    model.policy.learner.start(obs)
    model.policy.learner.itpm.q_values[0] = row
    return model, reflex, obs
