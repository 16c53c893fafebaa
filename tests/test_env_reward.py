"""The paper's reward and failure rules at their boundaries, and the back-off on failure."""

from __future__ import annotations

import math

import numpy as np
import pytest
from env_helpers import CORRIDOR, box, write_arena
from wallfollow import WallFollowingEnv
from wallfollow.task import TaskParams, reward

# the paper's lane and reward z (section 4)
LANE = TaskParams(r_minus=0.5, r_plus=1.1, lane_reward=0.1, out_of_lane_reward=-3.0, straight_deg=5.0)


@pytest.mark.parametrize(
    "r,steer,z,failure",
    [
        (0.8, 0.0, 0.1, False),  # in the lane, straight
        (0.8, 5.0, 0.1, False),  # |a| = 5° still counts as straight
        (0.8, -5.0, 0.1, False),
        (0.8, 5.0001, 0.0, False),  # a turn inside the lane: 0
        (0.8, -15.0, 0.0, False),
        (0.5, 0.0, -3.0, True),  # r ≤ r−: out
        (0.5000001, 0.0, 0.1, False),
        (1.1, 0.0, -3.0, True),  # r ≥ r+: out
        (1.0999999, 30.0, 0.0, False),
        (0.2, 30.0, -3.0, True),
        (2.4, 0.0, -3.0, True),
    ],
)
def test_reward_at_the_boundaries(r, steer, z, failure):
    assert reward(r, steer, LANE) == (z, failure)


@pytest.fixture
def env(tmp_path):
    env = WallFollowingEnv(arena=write_arena(tmp_path, CORRIDOR, name="corridor"), sensing="ideal")
    env.reset(seed=0)
    return env


def place(env, x, y, heading):
    env.pose[:] = (x, y, heading)
    env._perceive()


def test_leaving_the_lane_backs_off_keeping_the_new_heading(env):
    place(env, 5.0, 0.55, -math.pi / 2)  # 0.55 m from the south wall, facing it
    _, z, terminated, truncated, info = env.step(np.array([0.5], dtype=np.float32))  # 15° right, then drive
    assert info["failure"] and z == -3.0
    assert not terminated and not truncated  # the task never ends
    h = -math.pi / 2 - math.radians(15.0)
    # the situation the action led to: 0.55 + 0.125 sin(h) from the wall
    assert info["distance"] == pytest.approx(0.55 + 0.125 * math.sin(h), abs=1e-9)
    assert info["true_distance"] == pytest.approx(info["distance"], abs=1e-9)
    # backed up to where it was, still turned
    assert info["pose"] == (pytest.approx(5.0), pytest.approx(0.55), pytest.approx(h))
    assert info["failures"] == 1
    # the next observation is sensed there: r = 0.55 again
    assert env.sector_distances.min() == pytest.approx(0.55, abs=1e-9)


def test_too_far_is_a_failure_too(tmp_path):
    env = WallFollowingEnv(arena=write_arena(tmp_path, box(0.0, 0.0, 8.0, 6.0), name="room"), sensing="ideal")
    env.reset(seed=0)
    place(env, 4.0, 1.0, math.pi / 2)  # 1.0 m from the south wall, driving away from it
    _, z, _, _, info = env.step(np.array([0.0], dtype=np.float32))
    assert info["failure"] and z == -3.0
    assert info["distance"] == pytest.approx(1.125)  # r ≥ r+
    assert info["pose"][1] == pytest.approx(1.0)  # backed off


def test_no_back_off_from_a_situation_already_out_of_the_lane(env):
    place(env, 5.0, 0.45, 0.0)  # out of the lane (too close): the move is judged, not reverted
    _, z, _, _, info = env.step(np.array([-1.0], dtype=np.float32))  # 30° left, away from the south wall
    y = 0.45 + 0.125 * math.sin(math.radians(30))
    assert info["distance"] == pytest.approx(y)
    assert not info["failure"] and z == 0.0  # back inside the lane, but not straight
    assert info["pose"][1] == pytest.approx(y)
    place(env, 5.0, 0.45, math.radians(5))
    _, z, _, _, info = env.step(np.array([0.0], dtype=np.float32))
    assert info["failure"] and z == -3.0  # still out: a failure, and the robot moves on
    assert info["pose"][1] == pytest.approx(0.45 + 0.125 * math.sin(math.radians(5)))


def test_a_straight_step_in_the_lane_earns_the_lane_reward(env):
    place(env, 5.0, 0.8, 0.0)
    _, z, _, _, info = env.step(np.array([0.0], dtype=np.float32))
    assert z == 0.1 and not info["failure"] and info["distance"] == pytest.approx(0.8)
    _, z, _, _, info = env.step(np.array([0.5], dtype=np.float32))
    assert z == 0.0  # a 15° turn in the lane
    assert info["steer_total_deg"] == pytest.approx(15.0)


@pytest.mark.parametrize("r_minus,r_plus", [(0.4, 1.3), (0.6, 1.0)])
def test_the_lane_is_configurable(tmp_path, r_minus, r_plus):
    env = WallFollowingEnv(
        arena=write_arena(tmp_path, CORRIDOR, name="corridor"),
        sensing="ideal",
        r_minus=r_minus,
        r_plus=r_plus,
    )
    env.reset(seed=0)
    place(env, 5.0, r_minus + 0.05, -math.pi / 2)
    _, z, _, _, info = env.step(np.array([0.0], dtype=np.float32))
    assert info["failure"] and z == -3.0
