"""The checks of :class:`wallfollow.WallFollowingEnv`'s keyword arguments, done once at construction.

Every argument is checked for its type and its bounds before anything is built, so a hostile value gets a
``ValueError`` (out of bounds, not finite, not one of the choices) or an :class:`OptionTypeError` (the wrong
type) that names the argument, the bound and the value, in microseconds: never a hang in ``reset()``
(``warmup_scans=10**9``), a ``MemoryError`` (``grid_size=99999``), an ``OverflowError`` (``grid_cell=1e-300``)
or a raw ``TypeError`` from deep inside. The bounds are constants of this module, stated in the env's
docstring (Arguments); the paper's values lie well inside them.
"""

from __future__ import annotations

import difflib
import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from wallfollow.reflex import REFLEXES
from wallfollow.world.arena import Arena, load_arena, parse_arena

__all__ = [
    "FLAGS",
    "MAX_ABS_REWARD",
    "MAX_GRID_SIZE",
    "MAX_LANE_DISTANCE",
    "MAX_WARMUP_SCANS",
    "NUMBERS",
    "RENDER_MODES",
    "SENSING_MODES",
    "Bound",
    "OptionTypeError",
    "build_arena",
    "check_env_kwargs",
]

SENSING_MODES = ("grid", "ideal")
RENDER_MODES = ("human", "rgb_array")
FOLLOW_SIDES = ("left", "right")

MAX_GRID_SIZE = 501  # cells per side: 2 MiB per grid array, construction ~0.03 s (the paper's grid: 33)
MAX_WARMUP_SCANS = 100  # scans at reset: ~0.3 s with the largest grid (default 3)
MAX_LANE_DISTANCE = 50.0  # [m] r_minus, r_plus: half of wallfollow.world.arena.MAX_EXTENT (paper: 0.5, 1.1)
MAX_ABS_REWARD = 1e6  # |z| of the reward constants: float32 keeps them, and sums of them, finite (paper: 3)


class OptionTypeError(TypeError, ValueError):
    """An env argument of the wrong type. A ``TypeError``, and a ``ValueError`` too: the constructor raised
    ``ValueError`` for such arguments before, and ``except ValueError`` keeps working."""


@dataclass(frozen=True)
class Bound:
    """The allowed range of a numeric argument: ``low``..``high``, each end open or closed.

    :param low: the lower bound
    :param high: the upper bound
    :param low_open: ``low`` itself is excluded
    :param high_open: ``high`` itself is excluded
    :param integer: the argument must be an int (a Python or numpy integer, not a bool)
    :param unit: the unit, for the message (``"m"``, ``"deg"``...)
    """

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    unit: str = ""

    def describe(self) -> str:
        """The range as text, e.g. ``(0, 50] [m]``."""
        opening, closing = "(" if self.low_open else "[", ")" if self.high_open else "]"
        interval = f"{opening}{self.low:g}, {self.high:g}{closing}"
        return f"{interval} [{self.unit}]" if self.unit else interval

    def contains(self, value: float) -> bool:
        """Whether ``value`` (finite) lies in the range."""
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below


#: The numeric arguments and their bounds (start_margin's depends on the lane: see check_env_kwargs).
NUMBERS: dict[str, Bound] = {
    "max_steer_deg": Bound(0.0, 180.0, low_open=True, unit="deg"),
    "r_minus": Bound(0.0, MAX_LANE_DISTANCE, low_open=True, unit="m"),  # r−
    "r_plus": Bound(0.0, MAX_LANE_DISTANCE, low_open=True, unit="m"),  # r+
    "lane_reward": Bound(-MAX_ABS_REWARD, MAX_ABS_REWARD),
    "out_of_lane_reward": Bound(-MAX_ABS_REWARD, MAX_ABS_REWARD),
    "straight_deg": Bound(0.0, 180.0, low_open=True, unit="deg"),
    "robot_radius": Bound(0.0, 2.0, low_open=True, unit="m"),
    "speed": Bound(0.0, 10.0, low_open=True, unit="m/s"),
    "control_period": Bound(0.0, 10.0, low_open=True, unit="s"),
    "sonar_noise": Bound(0.0, 1.0),
    "sonar_beam_width_deg": Bound(0.0, 90.0, low_open=True, high_open=True, unit="deg"),
    "sonar_max_range": Bound(0.15, 100.0, low_open=True, unit="m"),  # above SensorSpec's 0.15 m minimum
    "sonar_specular_angle_deg": Bound(0.0, 90.0, unit="deg"),
    "sonar_specular_prob": Bound(0.0, 1.0),
    "ir_max_range": Bound(0.0, 100.0, low_open=True, unit="m"),
    "ir_noise": Bound(0.0, 1.0, unit="m"),
    "grid_size": Bound(3, MAX_GRID_SIZE, integer=True),  # and odd: the robot sits in the centre cell
    "grid_cell": Bound(0.001, 1.0, unit="m"),  # a 1 mm cell keeps world cell indices small (floor(x / cell))
    "warmup_scans": Bound(0, MAX_WARMUP_SCANS, integer=True),
    "start_margin": Bound(0.0, MAX_LANE_DISTANCE, unit="m"),  # and below (r_plus - r_minus) / 2
}

#: The arguments that take one of a few values.
CHOICES: dict[str, tuple[Any, ...]] = {
    "sensing": SENSING_MODES,
    "follow_side": FOLLOW_SIDES,
    "reflex": tuple(sorted(REFLEXES)),
    "render_mode": (None, *RENDER_MODES),
}

#: The True/False arguments (a bool or a numpy bool; 0 and 1 are refused).
FLAGS = ("continuous", "sensor_noise", "reflex_recovery")

_OWNER = "WallFollowingEnv"


def _short(value: object, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters (a message never quotes a 300-digit number whole)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**30:
        return f"an int of about 10**{len(str(abs(value))) - 1}" if abs(value) < 10**4000 else "a huge int"
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 3]}..."


def _number(name: str, value: object, bound: Bound) -> float | int:
    """``value`` as a Python float (int for an integer bound), checked against ``bound``."""
    integer_types = (int, np.integer)
    wanted = integer_types if bound.integer else (int, float, np.integer, np.floating)
    if isinstance(value, bool | np.bool_) or not isinstance(value, wanted):
        kind, got = "an int" if bound.integer else "a real number", type(value).__name__
        raise OptionTypeError(
            f"{_OWNER}: {name} must be {kind} in {bound.describe()}, got {got} {_short(value)}"
        )
    if bound.integer:
        number: float | int = int(value)
        if not bound.contains(number):
            raise ValueError(f"{_OWNER}: {name} must be an int in {bound.describe()}, got {_short(number)}")
        return number
    if isinstance(value, int | np.integer) and abs(int(value)) > 10**30:
        raise ValueError(
            f"{_OWNER}: {name} must be a finite number in {bound.describe()}, got {_short(value)}"
        )
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{_OWNER}: {name} must be a finite number in {bound.describe()}, got {number!r}")
    if not bound.contains(number):
        raise ValueError(f"{_OWNER}: {name} must be in {bound.describe()}, got {number:g}")
    return number


def _choice(name: str, value: object, choices: tuple[Any, ...]) -> Any:
    if value is not None and not isinstance(value, str):
        kind = type(value).__name__
        raise OptionTypeError(f"{_OWNER}: {name} must be one of {list(choices)}, got {kind} {_short(value)}")
    if value not in choices:
        raise ValueError(f"{_OWNER}: {name} must be one of {list(choices)}, got {_short(value)}")
    return value


def _flag(name: str, value: object) -> bool:
    if not isinstance(value, bool | np.bool_):
        kind = type(value).__name__
        raise OptionTypeError(f"{_OWNER}: {name} must be True or False, got {kind} {_short(value)}")
    return bool(value)


def _arena(value: object) -> object:
    if isinstance(value, dict) or (isinstance(value, str) and value) or isinstance(value, os.PathLike):
        return value
    raise OptionTypeError(
        f"{_OWNER}: arena must be a shipped arena name (a str such as 'room'), a path to an arena JSON file,"
        f" or a dict in that file's format (wallfollow.world.arena.parse_arena), got {type(value).__name__}"
        f" {_short(value)}"
    )


def _unknown(names: list[str]) -> None:
    known = sorted([*NUMBERS, *CHOICES, *FLAGS, "arena"])
    hints = {name: difflib.get_close_matches(name, known, n=1) for name in names}
    said = ", ".join(f"{name!r}" + (f" (did you mean {h[0]!r}?)" if h else "") for name, h in hints.items())
    raise OptionTypeError(f"{_OWNER}: unknown keyword argument(s) {said}; the arguments are {known}")


def check_env_kwargs(kwargs: dict[str, Any], unknown: dict[str, Any] | None = None) -> dict[str, Any]:
    """Check every keyword argument of ``WallFollowingEnv`` and return them normalised (Python floats,
    ints and bools), in microseconds, before anything is built.

    :param kwargs: the constructor's arguments by name (all of them)
    :param unknown: arguments the constructor does not take (refused, with the nearest valid name)
    :return: ``kwargs`` with each number a Python float (int for ``grid_size`` and ``warmup_scans``) and
        each flag a bool
    :raises ValueError: a value out of its bounds, not finite, or not one of the choices (the message names
        the argument, the bound and the value)
    :raises OptionTypeError: a value of the wrong type, or an unknown argument (a ``TypeError`` and a
        ``ValueError``)
    """
    if unknown:
        _unknown(sorted(unknown))
    checked = dict(kwargs)
    checked["arena"] = _arena(kwargs["arena"])
    for name in FLAGS:
        checked[name] = _flag(name, kwargs[name])
    for name, choices in CHOICES.items():
        checked[name] = _choice(name, kwargs[name], choices)
    for name, bound in NUMBERS.items():
        checked[name] = _number(name, kwargs[name], bound)
    if checked["grid_size"] % 2 == 0:
        raise ValueError(
            f"{_OWNER}: grid_size must be odd (the robot sits in the centre cell), got {checked['grid_size']}"
        )
    r_minus, r_plus = checked["r_minus"], checked["r_plus"]
    if not r_minus < r_plus:
        raise ValueError(
            f"{_OWNER}: the lane needs r_minus < r_plus, got r_minus={r_minus:g} and r_plus={r_plus:g}"
        )
    if not checked["start_margin"] < (r_plus - r_minus) / 2:
        raise ValueError(
            f"{_OWNER}: start_margin must be in [0, (r_plus - r_minus) / 2) = [0, {(r_plus - r_minus) / 2:g})"
            f" [m], got {checked['start_margin']:g}"
        )
    return checked


def build_arena(arena: object, robot_radius: float, clearance: float) -> Arena:
    """The arena of a checked ``arena`` argument: a shipped name or a path (``load_arena``) or a dict in the
    arena file's format (``parse_arena``, checked exactly as a file's decoded JSON is).

    :param arena: what :func:`check_env_kwargs` accepted
    :param robot_radius: the body's radius [m]
    :param clearance: some free point must be at least this far from every edge [m]
    :raises wallfollow.ArenaError: (a ValueError) naming the arena and the problem
    """
    if isinstance(arena, dict):
        return parse_arena(arena, "arena dict", robot_radius=robot_radius, clearance=clearance)
    return load_arena(arena, robot_radius=robot_radius, clearance=clearance)  # type: ignore[arg-type]
