"""The paper's Table 1 and section 2.1's f = 1/2, read from ContinuousActionQ's signature: written once there.

``TDLearner`` and ``ITPM`` take the hyperparameters as required keyword arguments; the tests build them with
``learner_kwargs(...)`` / ``map_kwargs(...)`` (Table 1, with the given overrides).
"""

from __future__ import annotations

import inspect
from typing import Any

from sb3_cq import ContinuousActionQ

_DEFAULTS = {
    name: parameter.default
    for name, parameter in inspect.signature(ContinuousActionQ.__init__).parameters.items()
    if parameter.default is not inspect.Parameter.empty
}
LEARNER_NAMES = (
    "learning_rate",  # α
    "receptive_field",  # k_r
    "initial_q",  # k_q
    "nearest_lr",  # δ
    "neighbor_lr",  # δ_r
    "exploration_rate",  # ε
    "trace_decay",  # λ
    "gamma",  # γ
    "average_reward_lr",  # β0
    "other_q_fraction",  # f (section 2.1: 1/2)
)
MAP_NAMES = ("receptive_field", "nearest_lr", "neighbor_lr")


def learner_kwargs(**overrides: Any) -> dict[str, Any]:
    """Table 1's hyperparameters of a TDLearner, with ``overrides``."""
    return {**{name: _DEFAULTS[name] for name in LEARNER_NAMES}, **overrides}


def map_kwargs(**overrides: Any) -> dict[str, Any]:
    """Table 1's hyperparameters of an ITPM, with ``overrides``."""
    return {**{name: _DEFAULTS[name] for name in MAP_NAMES}, **overrides}
