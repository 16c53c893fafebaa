"""sb3-cq: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) for Stable-Baselines3.

The public names are imported when first used (PEP 562), not by ``import sb3_cq``: the algorithm brings
torch, Stable-Baselines3 and numba (nearly all of the import's time, ``python -X importtime``), which a
script that only wraps an env, reads a zoo entry or asks for ``--help`` does not need. ``from sb3_cq import
ContinuousActionQ`` imports exactly what it did before.
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sb3_cq.caq import ContinuousActionQ, ITPMPolicy
    from sb3_cq.reflexes.gym_tasks import (
        REFLEXES,
        CartPoleReflex,
        LunarLanderReflex,
        MountainCarReflex,
        PendulumReflex,
        reflex_for,
    )
    from sb3_cq.wrappers.action_grid import GridActionWrapper, GridReflex
    from sb3_cq.wrappers.action_repeat import ActionRepeat
    from sb3_cq.wrappers.failures import TerminationFailure
    from sb3_cq.wrappers.residual import ResidualReflexWrapper
    from sb3_cq.wrappers.reward_scale import AffineReward

try:  # one source: pyproject.toml's version, read back from the installed distribution's metadata
    __version__ = version("sb3-cq")
except PackageNotFoundError:  # a source tree put on sys.path without installing it
    __version__ = "0+unknown"

#: Each public name -> the module that defines it (imported on first use).
_EXPORTS = {
    "ActionRepeat": "sb3_cq.wrappers.action_repeat",
    "AffineReward": "sb3_cq.wrappers.reward_scale",
    "CartPoleReflex": "sb3_cq.reflexes.gym_tasks",
    "ContinuousActionQ": "sb3_cq.caq",
    "GridActionWrapper": "sb3_cq.wrappers.action_grid",
    "GridReflex": "sb3_cq.wrappers.action_grid",
    "ITPMPolicy": "sb3_cq.caq",
    "LunarLanderReflex": "sb3_cq.reflexes.gym_tasks",
    "MountainCarReflex": "sb3_cq.reflexes.gym_tasks",
    "PendulumReflex": "sb3_cq.reflexes.gym_tasks",
    "REFLEXES": "sb3_cq.reflexes.gym_tasks",
    "ResidualReflexWrapper": "sb3_cq.wrappers.residual",
    "TerminationFailure": "sb3_cq.wrappers.failures",
    "reflex_for": "sb3_cq.reflexes.gym_tasks",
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
    "TerminationFailure",
    "__version__",
    "reflex_for",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'sb3_cq' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
