"""Range sensors of a Nomad-200-like robot: a ring of 16 sonars and a ring of 16 infrared sensors.

Sensor k of each ring points at ``k * 22.5°`` counter-clockwise from the heading (0 = ahead, 4 = left,
12 = right). Readings are ranges measured from the robot's centre [m] (a reading from the rim plus the
body radius), so the occupancy grid, which is centred on the robot, uses them directly.

Sonar (Polaroid 6500): a cone of ``sonar_beam_width_deg``; the echo comes from the nearest surface in
the cone (``SONAR_CONE_RAYS`` rays across it). When the surface that returned it is hit at a steep
angle of incidence (beyond ``sonar_specular_angle_deg`` from its normal) the echo is lost with
probability ``sonar_specular_prob`` and the sonar reads its maximum range (a specular miss). Gaussian
range noise of ``sonar_noise`` (relative). Infrared: one narrow ray, range up to ``ir_max_range``, Gaussian
noise of ``ir_noise`` [m]; beyond its range it reads its maximum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from wallfollow.world.geometry import ray_cast

N_RING = 16  # sensors per ring (Nomad 200)
RING_STEP = 2.0 * math.pi / N_RING  # [rad] 22.5° between sensors
SONAR_CONE_RAYS = 5  # rays cast across one sonar cone


class SensorParams(NamedTuple):
    """The range-sensor models as the compiled kernels read them (:meth:`SensorSpec.kernel_params`)."""

    sonar_min: float  # [m] closest sonar range, from the robot's centre
    sonar_max: float  # [m] farthest sonar range (a reading of it: no echo), from the centre
    sonar_half_cone: float  # [rad] half the sonar cone
    sonar_sigma: float  # [1] σ of the sonar range noise, relative (0 without noise)
    sonar_cos_specular: float  # [1] cos of the incidence angle beyond which echoes may be lost
    sonar_p_specular: float  # [1] probability that such an echo is lost (0 without noise)
    ir_max: float  # [m] farthest infrared range, from the centre
    ir_sigma: float  # [m] σ of the infrared range noise (0 without noise)


class Readings(NamedTuple):
    """One reading of both rings, written by :func:`sense`: ranges from the robot's centre [m]."""

    sonar: np.ndarray  # (16,) [m]
    infrared: np.ndarray  # (16,) [m]

    @classmethod
    def zeros(cls) -> Readings:
        return cls(np.zeros(N_RING, dtype=np.float64), np.zeros(N_RING, dtype=np.float64))


@dataclass(frozen=True)
class SensorSpec:
    """Range-sensor models (defaults: environment.md, Nomad 200 and Polaroid 6500 data sheets).

    :param noise: add sensor noise and specular misses; False gives exact readings
    :param sonar_min_range: closest measurable range from the rim [m]
    :param sonar_max_range: farthest measurable range from the rim [m]
    :param sonar_beam_width_deg: full width of the sonar cone [deg]
    :param sonar_noise: standard deviation of the sonar range noise, relative to the range
    :param sonar_specular_angle_deg: incidence angle from the surface normal beyond which echoes may be
        lost [deg]
    :param sonar_specular_prob: probability that such an echo is lost (a max-range reading)
    :param ir_max_range: farthest infrared range from the rim [m]
    :param ir_noise: standard deviation of the infrared range noise [m]
    """

    noise: bool = True
    sonar_min_range: float = 0.15  # [m]
    sonar_max_range: float = 6.5  # [m]
    sonar_beam_width_deg: float = 25.0  # [deg]
    sonar_noise: float = 0.01  # [1] relative σ
    sonar_specular_angle_deg: float = 60.0  # [deg]
    sonar_specular_prob: float = 0.5  # [1]
    ir_max_range: float = 0.6  # [m]
    ir_noise: float = 0.01  # [m] σ

    def __post_init__(self) -> None:
        positive = ("sonar_max_range", "sonar_beam_width_deg", "ir_max_range")
        nonneg = ("sonar_min_range", "sonar_noise", "ir_noise")
        for name in positive + nonneg + ("sonar_specular_angle_deg", "sonar_specular_prob"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value)):
                raise ValueError(f"SensorSpec.{name} must be a finite number, got {value!r}")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"SensorSpec.{name} must be > 0, got {getattr(self, name)!r}")
        for name in nonneg:
            if getattr(self, name) < 0:
                raise ValueError(f"SensorSpec.{name} must be >= 0, got {getattr(self, name)!r}")
        if not 0.0 <= self.sonar_specular_prob <= 1.0:
            raise ValueError(
                f"SensorSpec.sonar_specular_prob must be in [0, 1], got {self.sonar_specular_prob!r}"
            )
        if not 0.0 <= self.sonar_specular_angle_deg <= 90.0:
            raise ValueError(
                "SensorSpec.sonar_specular_angle_deg must be in [0, 90], "
                f"got {self.sonar_specular_angle_deg!r}"
            )
        if self.sonar_min_range >= self.sonar_max_range:
            raise ValueError("SensorSpec.sonar_min_range must be below sonar_max_range")
        if self.sonar_beam_width_deg >= 90.0:
            raise ValueError(
                f"SensorSpec.sonar_beam_width_deg must be < 90, got {self.sonar_beam_width_deg!r}"
            )

    def kernel_params(self, radius: float) -> SensorParams:
        """The models as ``sense`` takes them: ranges from the centre of a robot of ``radius`` [m], angles
        [rad], the noise levels (0 without noise)."""
        return SensorParams(
            sonar_min=float(radius + self.sonar_min_range),
            sonar_max=float(radius + self.sonar_max_range),
            sonar_half_cone=math.radians(self.sonar_beam_width_deg) / 2.0,
            sonar_sigma=float(self.sonar_noise if self.noise else 0.0),
            sonar_cos_specular=math.cos(math.radians(self.sonar_specular_angle_deg)),
            sonar_p_specular=float(self.sonar_specular_prob if self.noise else 0.0),
            ir_max=float(radius + self.ir_max_range),
            ir_sigma=float(self.ir_noise if self.noise else 0.0),
        )


@njit(cache=True)
def sense(
    x: float,
    y: float,
    heading: float,
    segs: np.ndarray,
    params: SensorParams,
    normal_noise: np.ndarray,
    uniform_noise: np.ndarray,
    readings: Readings,
) -> None:
    """Read both rings at pose (x [m], y [m], heading [rad]) into ``readings`` (16 ranges each [m]).

    ``params`` is ``SensorSpec.kernel_params``; ``normal_noise`` (32,) and ``uniform_noise`` (16,) are
    drawn by the caller from the environment's own generator, so rollouts are reproducible.
    """
    s_min = params.sonar_min
    s_max = params.sonar_max
    half_cone = params.sonar_half_cone
    s_sigma = params.sonar_sigma
    cos_spec = params.sonar_cos_specular
    p_spec = params.sonar_p_specular
    ir_max = params.ir_max
    ir_sigma = params.ir_sigma
    sonar = readings.sonar
    infrared = readings.infrared
    for k in range(N_RING):
        a = heading + k * RING_STEP
        best = s_max
        best_cos = 1.0
        for m in range(SONAR_CONE_RAYS):
            b = a + half_cone * (2.0 * m / (SONAR_CONE_RAYS - 1) - 1.0)
            t, c = ray_cast(x, y, math.cos(b), math.sin(b), segs, s_max)
            if t < best:
                best = t
                best_cos = c
        if best < s_max:
            if best_cos < cos_spec and uniform_noise[k] < p_spec:
                best = s_max  # specular miss: the echo bounced away
            else:
                best = best * (1.0 + s_sigma * normal_noise[k])
                best = min(s_max, max(s_min, best))
        sonar[k] = best
        t, _ = ray_cast(x, y, math.cos(a), math.sin(a), segs, ir_max)
        if t < ir_max:
            t = min(ir_max, max(0.0, t + ir_sigma * normal_noise[N_RING + k]))
        infrared[k] = t
