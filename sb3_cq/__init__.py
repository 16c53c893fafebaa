"""sb3-cq: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) for Stable-Baselines3."""

from sb3_cq.caq import ContinuousActionQ, ITPMPolicy

__version__ = "0.1.0"

__all__ = ["ContinuousActionQ", "ITPMPolicy", "__version__"]
