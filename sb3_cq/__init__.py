"""sb3-cq: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) for Stable-Baselines3."""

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
