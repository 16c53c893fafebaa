"""The names of the paper suite's groups, shared by the suite that runs them and the report that reads
them."""

from __future__ import annotations

__all__ = ["SAFE_SUFFIX", "VARIANTS", "variant_group"]

#: The four learners of the paper (sections 3.1-3.3): (action_mode, reward_mode).
VARIANTS = (
    ("discrete", "discounted"),
    ("continuous", "discounted"),
    ("discrete", "average"),
    ("continuous", "average"),
)
#: The suffix of the paper suite's second column: the same experiments with the env's safe reflex.
SAFE_SUFFIX = "-safe"


def variant_group(action_mode: str, reward_mode: str) -> str:
    return f"caq-{action_mode}-{reward_mode}"
