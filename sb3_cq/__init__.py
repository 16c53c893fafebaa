"""sb3-cq: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) for Stable-Baselines3."""

__version__ = "0.1.0"
