"""The small checks every input check of ContinuousActionQ is made of (``sb3_cq.common.validation`` and
``sb3_cq.common.options``): a value named in an error message, a finite number, a number in a range, a
number or SB3 schedule, and the limits they share.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from numbers import Real
from typing import Any

__all__ = ["MAX_INITIAL_Q", "NO_REFLEX", "bounded", "brief", "finite_number", "scheduled"]

NO_REFLEX = "none"  # reflex="none": unbiased initialisation, asked for explicitly
MAX_INITIAL_Q = 1e6  # |k_q|: the blend squares differences of Q-values, which must stay far from overflow


def brief(value: Any, limit: int = 200) -> str:
    """``repr(value)`` for an error message: at most ``limit`` characters (then how long it was), and never
    an exception of its own (an object whose ``__repr__`` raises, such as an incomplete reflex, is named by
    its class).

    :param value: anything
    :param limit: the most characters kept
    """
    try:
        text = repr(value)
    except Exception as error:  # a message about a broken object must not fail on that object
        return f"<{type(value).__qualname__} object (its repr raised {type(error).__name__})>"
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text):,} characters)"


def finite_number(name: str, value: Any) -> float:
    """``value`` as a float: a TypeError unless a real number (bool refused), a ValueError unless finite."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def bounded(name: str, value: Any, inside: Callable[[float], bool], why: str) -> float:
    """``value`` as a finite float (``finite_number``) for which ``inside`` holds, else a ValueError
    "<why>, got <value>"."""
    number = finite_number(name, value)
    if not inside(number):
        raise ValueError(f"{why}, got {number}")
    return number


def scheduled(name: str, symbol: str, setting: Any, progress_remaining: float) -> tuple[Any, str]:
    # a hyperparameter that is a number or an SB3 schedule of the remaining progress: its value now, and
    # how a message names it
    if not callable(setting):
        return setting, f"{name} ({symbol})"
    try:
        value = setting(progress_remaining)
    except Exception as error:
        raise ValueError(
            f"the {name} schedule raised when called with {progress_remaining}: {error!r}"
        ) from error
    return value, f"the {name} schedule's value at progress_remaining {progress_remaining}"
