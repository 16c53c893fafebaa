"""wallfollow: Gymnasium environments of a simulated Nomad-200-like wall-following robot."""

__version__ = "0.1.0"
