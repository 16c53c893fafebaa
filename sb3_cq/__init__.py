"""sb3-cq: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) for Stable-Baselines3.

The names below are imported on first use (PEP 562), so that ``wallfollow`` can import
:mod:`sb3_cq.reflex_protocol` without loading torch and SB3.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sb3_cq.action_grid import GridActionWrapper, GridReflex
    from sb3_cq.action_repeat import ActionRepeat
    from sb3_cq.caq import ContinuousActionQ, ITPMPolicy
    from sb3_cq.reflexes import (
        REFLEXES,
        CartPoleReflex,
        LunarLanderReflex,
        MountainCarReflex,
        PendulumReflex,
        reflex_for,
    )
    from sb3_cq.residual import ResidualReflexWrapper
    from sb3_cq.reward_scale import AffineReward

__version__ = "0.1.0"

#: Each public name -> the module that defines it.
_EXPORTS = {
    "GridActionWrapper": "sb3_cq.action_grid",
    "GridReflex": "sb3_cq.action_grid",
    "ActionRepeat": "sb3_cq.action_repeat",
    "ContinuousActionQ": "sb3_cq.caq",
    "ITPMPolicy": "sb3_cq.caq",
    "REFLEXES": "sb3_cq.reflexes",
    "CartPoleReflex": "sb3_cq.reflexes",
    "LunarLanderReflex": "sb3_cq.reflexes",
    "MountainCarReflex": "sb3_cq.reflexes",
    "PendulumReflex": "sb3_cq.reflexes",
    "reflex_for": "sb3_cq.reflexes",
    "ResidualReflexWrapper": "sb3_cq.residual",
    "AffineReward": "sb3_cq.reward_scale",
}

__all__ = [
    "REFLEXES",
    "ActionRepeat",
    "AffineReward",
    "CartPoleReflex",
    "ContinuousActionQ",
    "GridActionWrapper",
    "GridReflex",
    "ITPMPolicy",
    "LunarLanderReflex",
    "MountainCarReflex",
    "PendulumReflex",
    "ResidualReflexWrapper",
    "__version__",
    "reflex_for",
]


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value  # once: later look-ups do not come here
        return value
    try:  # a submodule not imported yet (``import sb3_cq; sb3_cq.caq``), as when __init__ imported it
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as error:
        if error.name != f"{__name__}.{name}":
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
