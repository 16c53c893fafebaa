"""The wall-following task on top of the world: perception, lane, reward, failure and back-off.

One compiled kernel runs a whole control step (physics, both sensor rings, grid update, 16 sector
distances, reward, failure and back-off), so that the environment's Python ``step()`` only checks the
action and packs the result.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numba
import numpy as np
from numba import njit
from numba.core.dispatcher import Dispatcher

from wallfollow.world.geometry import nearest_distance
from wallfollow.world.grid import N_SECTORS, GridArrays, grid_mark, grid_shift, grid_update, ideal_sectors
from wallfollow.world.robot import move, tactile
from wallfollow.world.sensors import Readings, SensorParams, sense

# Paper, section 4: the lane and the reward z
R_MINUS = 0.5  # r− [m]
R_PLUS = 1.1  # r+ [m]
LANE_REWARD = 0.1  # z inside the lane with a straight action
OUT_OF_LANE_REWARD = -3.0  # z out of the lane
STRAIGHT_DEG = 5.0  # [deg] a in [−5°, +5°] counts as straight


class TaskParams(NamedTuple):
    """The lane and the reward z (paper, section 4) as the compiled control step reads them."""

    r_minus: float  # r− [m], the lane's inner edge
    r_plus: float  # r+ [m], its outer edge
    lane_reward: float  # z inside the lane with a straight action (paper: 0.1)
    out_of_lane_reward: float  # z out of the lane (paper: −3.0)
    straight_deg: float  # [deg] |a| up to this counts as straight (paper: 5)


class RobotState(NamedTuple):
    """The robot as the compiled kernels take it, one argument: its body, its senses and what they built.

    The arrays are the environment's own state, updated in place by :func:`perceive` and
    :func:`control_step`: hold on to them, never rebind them.
    """

    pose: np.ndarray  # (3,) float64 x [m], y [m], heading [rad]
    radius: float  # [m] of the disc-shaped body
    step_length: float  # [m] travelled in one control step
    touch: np.ndarray  # (20,) bool tactile switches (world/robot.py)
    sensors: SensorParams
    readings: Readings  # the last reading of both rings
    use_grid: bool  # sense through the occupancy grid (the paper), else exact sector distances
    ideal_range: float  # [m] the cap of an exact sector distance (half the grid's width)
    grid: GridArrays
    sectors: np.ndarray  # (16,) float64 dist_i [m] (paper, section 4)
    observation: np.ndarray  # (16,) float32 d_i = 1 / (1 + dist_i) (paper, section 4)


class StepResult(NamedTuple):
    """What :func:`control_step` returns: the situation the action led to, the one z judges."""

    reward: float  # z (paper, section 4)
    failure: bool  # the action took the robot out of the lane (r <= r− or r >= r+)
    collided: bool  # the move stopped at contact with an obstacle
    distance: float  # r = min_i dist_i [m], the perceived distance to the nearest obstacle
    true_distance: float  # [m] from the robot's centre to the nearest obstacle, geometrically


@njit(cache=True)
def reward(r: float, steer_deg: float, task: TaskParams):
    """The paper's reward z (section 4) and whether the step is a failure.

    z = z_lane if r− < r < r+ and |a| ≤ 5°; z_out if r ≤ r− or r ≥ r+ (a failure); 0 otherwise.
    r is the perceived distance to the wall [m], a the steering [deg].
    """
    if r <= task.r_minus or r >= task.r_plus:
        return task.out_of_lane_reward, True
    if abs(steer_deg) <= task.straight_deg:
        return task.lane_reward, False
    return 0.0, False


@njit(cache=True)
def perceived_distance(sectors: np.ndarray) -> float:
    """r = min_i dist_i [m] (paper, section 4): the perceived distance to the nearest obstacle."""
    r = sectors[0]
    for s in range(1, N_SECTORS):
        r = min(r, sectors[s])
    return r


@njit(cache=True)
def perceive(
    robot: RobotState, segs: np.ndarray, normal_noise: np.ndarray, uniform_noise: np.ndarray
) -> None:
    """Sense at ``robot.pose`` and write the 16 sector distances dist_i [m] and the observation d_i
    (paper, section 4): through the sensors and the occupancy grid, or by exact ray casting when
    ``robot.use_grid`` is False.

    ``segs`` are the arena's wall segments [m]; ``normal_noise`` (32,) and ``uniform_noise`` (16,) are
    the sensor noise of this reading (:func:`wallfollow.world.sensors.sense`).
    """
    x = robot.pose[0]
    y = robot.pose[1]
    heading = robot.pose[2]
    if robot.use_grid:
        grid = robot.grid
        h = grid.params.cell
        ix = math.floor(x / h)  # the world cell the robot is in becomes the grid's centre cell
        iy = math.floor(y / h)
        grid_shift(grid.log_odds, ix - grid.origin[0], iy - grid.origin[1], grid.scratch)
        grid.origin[0] = ix
        grid.origin[1] = iy
        sense(x, y, heading, segs, robot.sensors, normal_noise, uniform_noise, robot.readings)
        grid_update(grid, x, y, heading, robot.radius, robot.readings, robot.sensors, robot.sectors)
    else:
        ideal_sectors(x, y, heading, segs, robot.ideal_range, robot.sectors)
    for s in range(N_SECTORS):  # d_i = 1 / (1 + dist_i) (paper, section 4)
        robot.observation[s] = np.float32(1.0 / (1.0 + robot.sectors[s]))


@njit(cache=True)
def control_step(
    robot: RobotState,
    segs: np.ndarray,
    task: TaskParams,
    steer_deg: float,
    normal_noise: np.ndarray,
    uniform_noise: np.ndarray,
) -> StepResult:
    """One control step of the steering ``steer_deg`` [deg] (+ = right turn); ``robot`` is updated in place.

    ``normal_noise`` (2, 32) and ``uniform_noise`` (2, 16) hold the sensor noise of the step's two
    possible readings. The result's distances describe the situation the action led to (the one z
    judges). On a failure (paper, section 4: the robot "stops, moves back to return inside") the robot
    backs up to its position before the move, keeping the heading it turned to, and senses again there.
    Backing up returns inside only if the robot was inside before the move: from a situation already
    out of the lane (seen so after a back-off, as the grid integrates new readings) it moves on, so
    that the reflexes can bring it back instead of failing at the same spot for ever.
    """
    pose = robot.pose
    x0 = pose[0]
    y0 = pose[1]
    r0 = perceived_distance(robot.sectors)  # the r of the situation the action was chosen in
    was_inside = task.r_minus < r0 < task.r_plus
    motion = move(x0, y0, pose[2], math.radians(steer_deg), robot.step_length, robot.radius, segs)
    x = motion.x
    y = motion.y
    tactile(motion.contact_bearing, motion.heading, robot.touch)
    pose[0] = x
    pose[1] = y
    pose[2] = motion.heading
    perceive(robot, segs, normal_noise[0], uniform_noise[0])
    if motion.collided and robot.use_grid:  # the bumper's contact point, on the body's rim
        contact = motion.contact_bearing
        grid_mark(robot.grid, x + robot.radius * math.cos(contact), y + robot.radius * math.sin(contact))
    r = perceived_distance(robot.sectors)
    true_distance = nearest_distance(x, y, segs)
    z, failure = reward(r, steer_deg, task)
    if failure and was_inside:  # back off (section 4) and sense again there
        pose[0] = x0
        pose[1] = y0
        perceive(robot, segs, normal_noise[1], uniform_noise[1])
    return StepResult(z, failure, motion.collided, r, true_distance)


def typed_once(kernel: Dispatcher, *args: Any) -> Callable[..., Any]:
    """``kernel`` compiled for the types of ``args``, as a function that skips numba's per-call typing.

    numba's dispatcher types every argument at each call, a named tuple in Python, field by field: for
    :class:`RobotState` that costs more than a tenth of a grid-sensing step, where positional arrays and
    numbers are typed in C. The environment calls :func:`control_step` with the same structures every
    step, so it types them once here. Call the result only with arguments of the types of ``args``: it
    does not check them.
    """
    return kernel.compile(tuple(numba.typeof(arg) for arg in args))
