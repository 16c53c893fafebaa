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


#: the five steering actions of the ε_f tests' learner (the reflex's column R is their column 5)
STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]


def column_learner(epsilon: float, **kwargs):
    """A continuous 2-D TDLearner with the reflex's column and ε_f = ``epsilon``, whose reflex always goes
    straight (action 2): k_q = 3, f = 0 and one field for the whole square, so a new unit is
    Q = [0, 0, 0, 0, 0, 3] on R. ``kwargs``: Table 1's overrides and the learner's ε_f options."""
    from table1 import learner_kwargs

    from sb3_cq.learners.td import TDLearner

    kwargs = {"other_q_fraction": 0.0, "initial_q": 3.0, "receptive_field": 5.0, **kwargs}
    return TDLearner(
        2, STEER, "continuous", reflex_index=lambda x: 2, seed=0, reflex_as_action=True,
        fixed_action_exploration=epsilon, **learner_kwargs(**kwargs),
    )  # fmt: skip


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


def random_walk(learner, seed: int, steps: int, failure_rate: float = 0.0):
    """``learner`` started at a random x in [0, 1)² and stepped ``steps`` times with rewards 0.1 or −3 and a
    failure with probability ``failure_rate``, all drawn from ``seed``: (the TD errors, the generator)."""
    rng = np.random.default_rng(seed)
    learner.start(rng.random(2))
    deltas = []
    for _ in range(steps):
        z, x = float(rng.choice([0.1, -3.0])), rng.random(2)
        failure = bool(rng.random() < failure_rate) if failure_rate else False  # no draw without failures
        deltas.append(learner.step(z, x, failure))
    return deltas, rng
