"""Kinematics of a Nomad-200-like synchro-drive robot: a disc that turns in place, then drives straight.

One control step: change the heading by the commanded steering angle, then move forward at a constant
speed for one control period. A move that would make the body overlap a wall or obstacle stops at
contact (exact swept-disc test) and is reported as a collision.

Sources for the defaults (environment.md): the Nomad 200 is 45–53 cm across (radius 0.25 m here),
steers at most 60°/s (so a 30° command needs 0.5 s: the control period), and drives at up to
0.5–0.6 m/s (0.25 m/s here: 12.5 cm per step, small against the 60 cm wide lane).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from wallfollow.world.geometry import nearest_point, sweep_disc

CONTACT_GAP = 1e-6  # [m] a blocked move stops this far short of contact, so the body never overlaps
N_TACTILE = 20  # Nomad 200 bumper switches, 18° each


@dataclass(frozen=True)
class RobotSpec:
    """The robot's body and motion.

    :param radius: body radius [m]
    :param speed: forward speed [m/s]
    :param control_period: duration of one control step [s]
    """

    radius: float = 0.25  # [m]
    speed: float = 0.25  # [m/s]
    control_period: float = 0.5  # [s]

    def __post_init__(self) -> None:
        for name in ("radius", "speed", "control_period"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"RobotSpec.{name} must be a finite number > 0, got {value!r}")

    @property
    def step_length(self) -> float:
        """Distance driven in one control step [m]."""
        return self.speed * self.control_period


class Motion(NamedTuple):
    """What :func:`move` returns: the new pose and the contact, if any."""

    x: float  # [m]
    y: float  # [m]
    heading: float  # [rad]
    collided: bool  # the drive was blocked by an obstacle
    contact_bearing: float  # [rad] world bearing of the contact point from the centre (nan without contact)


@njit(cache=True)
def move(
    x: float, y: float, heading: float, steer: float, step_length: float, radius: float, segs: np.ndarray
) -> Motion:
    """One kinematic step: turn by ``steer`` [rad] (+ = clockwise, a right turn), drive ``step_length``
    [m]; stops at contact with an obstacle."""
    h = heading - steer  # + steer is a right (clockwise) turn: the heading angle decreases
    h = math.atan2(math.sin(h), math.cos(h))
    vx = step_length * math.cos(h)
    vy = step_length * math.sin(h)
    t = sweep_disc(x, y, vx, vy, radius, segs)
    collided = t < 1.0
    contact = np.nan
    if collided:
        # back off a hair from contact, along the path
        back = CONTACT_GAP / step_length if step_length > 0 else 0.0
        t = max(0.0, t - back)
    nx = x + t * vx
    ny = y + t * vy
    if collided:
        qx, qy, _ = nearest_point(nx, ny, segs)
        contact = math.atan2(qy - ny, qx - nx)
    return Motion(nx, ny, h, collided, contact)


@njit(cache=True)
def tactile(contact_bearing: float, heading: float, out: np.ndarray) -> None:
    """Fire the bumper switch facing the contact (of ``out``'s 20, 18° each, switch 0 centred ahead,
    counter-clockwise); clear all when ``contact_bearing`` is nan."""
    out[:] = False
    if math.isnan(contact_bearing):
        return
    n = out.shape[0]
    width = 2.0 * math.pi / n
    rel = (contact_bearing - heading) % (2.0 * math.pi)
    out[int(rel / width + 0.5) % n] = True
