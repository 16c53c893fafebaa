"""Range sensors and ray casting against known geometry (a wall at a known distance and angle)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from wallfollow.world.geometry import nearest_distance, ray_cast, wedge_distance
from wallfollow.world.sensors import N_RING, SONAR_CONE_RAYS, Readings, SensorSpec, sense

RADIUS = 0.25  # [m]
# a corridor 20 m long, 1.6 m wide, as segments
CORRIDOR = np.array(
    [[0.0, 0.0, 20.0, 0.0], [20.0, 0.0, 20.0, 1.6], [20.0, 1.6, 0.0, 1.6], [0.0, 1.6, 0.0, 0.0]],
    dtype=np.float64,
)


def read(x, y, heading, spec=None, segs=CORRIDOR, normal=None, uniform=None):
    spec = spec or SensorSpec(noise=False)
    readings = Readings.zeros()
    normal = np.zeros(2 * N_RING) if normal is None else normal
    uniform = np.ones(N_RING) if uniform is None else uniform
    sense(x, y, heading, segs, spec.kernel_params(RADIUS), normal, uniform, readings)
    return readings


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, 45.0, 60.0, -20.0])
def test_ray_cast_hits_a_wall_at_the_right_distance_and_incidence(angle_deg):
    a = math.radians(angle_deg)
    # a wall x = 2 seen from the origin: t = 2 / cos(a), incidence cos = cos(a)
    segs = np.array([[2.0, -10.0, 2.0, 10.0]])
    t, c = ray_cast(0.0, 0.0, math.cos(a), math.sin(a), segs, 100.0)
    assert t == pytest.approx(2.0 / math.cos(a), rel=1e-12)
    assert c == pytest.approx(math.cos(a), rel=1e-12)


def test_ray_cast_misses_behind_and_past_the_end():
    segs = np.array([[2.0, -1.0, 2.0, 1.0]])
    assert ray_cast(0.0, 0.0, -1.0, 0.0, segs, 5.0) == (5.0, 1.0)  # behind
    assert ray_cast(0.0, 0.0, math.cos(1.0), math.sin(1.0), segs, 5.0)[0] == 5.0  # passes above the end


@pytest.mark.parametrize("heading", [0.0, 0.2, -0.3])
def test_side_sonars_and_infrareds_read_the_perpendicular_distance(heading):
    # robot 0.8 m from both long walls; sensors 4 (left) and 12 (right) read about 0.8 m from the centre
    sonar, infrared = read(5.0, 0.8, heading)
    # the nearest wall point along the cone's SONAR_CONE_RAYS rays, spread over ±12.5°
    for k in (4, 12):
        beam = heading + k * math.radians(22.5)
        rays = beam + math.radians(12.5) * np.linspace(-1.0, 1.0, SONAR_CONE_RAYS)
        expected = np.min(0.8 / np.abs(np.sin(rays)))
        assert sonar[k] == pytest.approx(expected, rel=1e-9)
    # the infrared ray is a single ray: 0.8 / cos(its angle off the normal), beyond 0.85 m it reads its max
    for k in (4, 12):
        beam = heading + k * math.radians(22.5)
        t = 0.8 / abs(math.sin(beam))
        assert infrared[k] == pytest.approx(min(t, RADIUS + 0.6), rel=1e-9)


def test_forward_sonar_sees_the_nearest_surface_in_its_cone():
    sonar, infrared = read(5.0, 0.8, 0.0)
    # ahead the far wall is 15 m away, but the cone's edge (12.5°) meets a long wall at 0.8 / sin(12.5°)
    assert sonar[0] == pytest.approx(0.8 / math.sin(math.radians(12.5)), rel=1e-9)
    assert infrared[0] == RADIUS + 0.6  # nothing within the infrared range: max reading


def test_specular_miss_reads_max_range_at_steep_incidence():
    spec = SensorSpec(noise=True, sonar_noise=0.0, sonar_specular_prob=1.0, sonar_specular_angle_deg=60.0)
    sonar, _ = read(5.0, 0.8, 0.0, spec=spec, uniform=np.zeros(N_RING))
    assert sonar[0] == RADIUS + spec.sonar_max_range  # incidence 77.5°: the echo is lost
    assert sonar[4] == pytest.approx(0.8)  # head-on: never lost


def test_sonar_noise_is_relative_gaussian():
    spec = SensorSpec(noise=True, sonar_noise=0.01, sonar_specular_prob=0.0)
    normal = np.full(2 * N_RING, 2.0)  # +2 σ on every reading
    sonar, infrared = read(5.0, 0.8, 0.0, spec=spec, normal=normal)
    assert sonar[4] == pytest.approx(0.8 * 1.02)
    assert infrared[4] == pytest.approx(0.8 + 2.0 * spec.ir_noise)


def test_wedge_distance_is_exact():
    # corridor wall y = 1.6 seen from (5, 0.8); the wedge 45° ± 11.25° reaches it first along its 56.25° edge
    d = wedge_distance(
        5.0, 0.8, math.cos(math.pi / 4), math.sin(math.pi / 4), math.radians(11.25), CORRIDOR, 9.0
    )
    assert d == pytest.approx(0.8 / math.sin(math.radians(56.25)), rel=1e-12)
    # a wedge containing the perpendicular foot: exactly 0.8
    d = wedge_distance(5.0, 0.8, 0.0, 1.0, math.radians(11.25), CORRIDOR, 9.0)
    assert d == pytest.approx(0.8, rel=1e-12)
    assert nearest_distance(5.0, 0.8, CORRIDOR) == pytest.approx(0.8)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"sonar_max_range": 0.0},
        {"sonar_noise": -0.1},
        {"sonar_specular_prob": 1.5},
        {"sonar_beam_width_deg": 120.0},
        {"ir_max_range": float("nan")},
    ],
)
def test_bad_sensor_parameters_are_refused(kwargs):
    name = next(iter(kwargs))
    with pytest.raises(ValueError, match=name):
        SensorSpec(**kwargs)
