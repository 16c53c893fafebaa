"""ContinuousActionQ and its ITPMPolicy (Millán, Posenato & Dedieu, 2002)."""

from sb3_cq.caq.caq import ContinuousActionQ
from sb3_cq.caq.policies import ITPMPolicy

__all__ = ["ContinuousActionQ", "ITPMPolicy"]
