"""sb3-cq: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) for Stable-Baselines3."""

from importlib.metadata import PackageNotFoundError, version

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

try:  # one source: pyproject.toml's version, read back from the installed distribution's metadata
    __version__ = version("sb3-cq")
except PackageNotFoundError:  # a source tree put on sys.path without installing it
    __version__ = "0+unknown"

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
