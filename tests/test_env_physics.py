"""Analytic physics of the wall-following robot: straight motion, turning, collision blocking."""

from __future__ import annotations

import math

import numpy as np
import pytest
from env_helpers import CORRIDOR, box, write_arena
from wallfollow import WallFollowingEnv
from wallfollow.world.geometry import sweep_disc
from wallfollow.world.robot import move


@pytest.fixture
def corridor(tmp_path):
    return write_arena(tmp_path, CORRIDOR, name="corridor")


def place(env: WallFollowingEnv, x: float, y: float, heading: float) -> None:
    env.reset(seed=0)
    env.pose[:] = (x, y, heading)
    env._perceive()


@pytest.mark.parametrize("speed,period", [(0.25, 0.5), (0.4, 0.25), (0.1, 1.0)])
def test_straight_motion_is_v_times_t(corridor, speed, period):
    env = WallFollowingEnv(arena=corridor, sensing="ideal", speed=speed, control_period=period)
    place(env, 1.0, 0.8, 0.0)
    n = 40
    for _ in range(n):
        _, _, _, _, info = env.step(np.array([0.0], dtype=np.float32))
        assert not info["failure"] and not info["collision"]
    x, y, h = info["pose"]
    assert x == pytest.approx(1.0 + n * speed * period, abs=1e-9)  # x = x0 + v t
    assert y == pytest.approx(0.8, abs=1e-12)
    assert h == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    "action,steer_deg", [(1.0, 30.0), (0.5, 15.0), (-0.5, -15.0), (-1.0, -30.0), (0.1, 3.0)]
)
def test_turn_by_the_commanded_angle_then_drive(corridor, action, steer_deg):
    env = WallFollowingEnv(arena=corridor, sensing="ideal")
    place(env, 5.0, 0.8, 0.0)
    _, _, _, _, info = env.step(np.array([action], dtype=np.float32))
    steer_deg = float(np.float32(action)) * 30.0  # the float32 action, exactly
    assert info["steer_deg"] == steer_deg
    x, y, h = info["pose"]
    expected = -math.radians(steer_deg)  # + is a right (clockwise) turn
    assert h == pytest.approx(expected, abs=1e-12)
    assert x == pytest.approx(5.0 + 0.125 * math.cos(expected), abs=1e-12)
    assert y == pytest.approx(0.8 + 0.125 * math.sin(expected), abs=1e-12)


@pytest.mark.parametrize("index,steer_deg", [(0, -30.0), (1, -15.0), (2, 0.0), (3, 15.0), (4, 30.0)])
def test_discrete_actions_are_the_papers_five(corridor, index, steer_deg):
    env = WallFollowingEnv(arena=corridor, sensing="ideal", continuous=False)
    place(env, 5.0, 0.8, 0.0)
    _, _, _, _, info = env.step(index)
    assert info["steer_deg"] == steer_deg
    assert info["pose"][2] == pytest.approx(-math.radians(steer_deg), abs=1e-12)


def test_twelve_right_turns_of_30_degrees_make_a_full_circle(tmp_path):
    path = write_arena(tmp_path, box(0.0, 0.0, 6.0, 6.0), name="square")
    env = WallFollowingEnv(arena=path, sensing="ideal", r_minus=0.01, r_plus=10.0)
    place(env, 3.0, 3.0, 0.3)
    for _ in range(12):
        _, _, _, _, info = env.step(np.array([1.0], dtype=np.float32))
    x, y, h = info["pose"]
    assert math.cos(h - 0.3) == pytest.approx(1.0, abs=1e-12)
    # the twelve 12.5 cm chords of a regular dodecagon close the loop
    assert (x, y) == (pytest.approx(3.0, abs=1e-9), pytest.approx(3.0, abs=1e-9))


@pytest.mark.parametrize("heading_deg", [-90.0, -60.0, -120.0])
def test_collision_stops_at_contact_and_fires_the_tactile_sensor(corridor, heading_deg):
    # a lane so wide that nothing is a failure: the robot drives into the wall
    env = WallFollowingEnv(arena=corridor, sensing="ideal", r_minus=0.01, r_plus=10.0)
    place(env, 5.0, 0.8, math.radians(heading_deg))
    collided_at = None
    for k in range(12):
        _, _, _, _, info = env.step(np.array([0.0], dtype=np.float32))
        assert info["true_distance"] >= env.robot.radius - 1e-9  # the body never overlaps the wall
        if info["collision"]:
            collided_at = k
            break
    assert collided_at is not None
    # blocked at contact: the centre is one radius from the wall
    assert info["true_distance"] == pytest.approx(env.robot.radius, abs=1e-5)
    assert info["collisions"] == 1
    # the switch facing the wall (straight down, -90°) fires, and only it
    rel = (-math.pi / 2 - math.radians(heading_deg)) % (2 * math.pi)
    assert np.flatnonzero(env.tactile).tolist() == [round(rel / math.radians(18)) % 20]
    # the expected number of free steps before contact: (0.8 - 0.25) / (0.125 sin|heading|)
    free_steps = (0.8 - 0.25) / (0.125 * abs(math.sin(math.radians(heading_deg))))
    assert collided_at == math.floor(free_steps)


def test_sweep_disc_grazes_a_corner():
    # a segment end point 0.2 m beside the path of a 0.25 m disc, reached half way through the move
    segs = np.array([[0.5, 0.2, 0.5, 3.0]])
    t = sweep_disc(0.0, 0.0, 1.0, 0.0, 0.25, segs)
    # contact when |(t, 0) - (0.5, 0.2)| = 0.25: t = 0.5 - sqrt(0.25² - 0.2²)
    assert t == pytest.approx(0.5 - math.sqrt(0.25**2 - 0.2**2), abs=1e-12)
    assert sweep_disc(0.0, 0.0, 1.0, 0.0, 0.19, segs) == 1.0  # a thinner disc passes


def test_move_never_tunnels_through_a_thin_wall():
    segs = np.array([[0.3, -1.0, 0.3, 1.0]])
    x, _y, _h, collided, _ = move(0.0, 0.0, 0.0, 0.0, 2.0, 0.25, segs)
    assert collided
    assert x == pytest.approx(0.05, abs=1e-5)
