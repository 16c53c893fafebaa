"""The wall-following task on top of the world: perception, lane, reward, failure and back-off.

One compiled kernel runs a whole control step (physics, both sensor rings, grid update, 16 sector
distances, reward, failure and back-off), so that the environment's Python ``step()`` only checks the
action and packs the result.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from wallfollow.world.geometry import nearest_distance
from wallfollow.world.grid import GRID_CELL, N_SECTORS, grid_mark, grid_shift, grid_update, ideal_sectors
from wallfollow.world.robot import move, tactile
from wallfollow.world.sensors import IR_MAX, SONAR_HALF_CONE, SONAR_MAX, sense

# Paper, section 4: the lane and the reward z
R_MINUS = 0.5  # r− [m]
R_PLUS = 1.1  # r+ [m]
LANE_REWARD = 0.1  # z inside the lane with a straight action
OUT_OF_LANE_REWARD = -3.0  # z out of the lane
STRAIGHT_DEG = 5.0  # [deg] a in [−5°, +5°] counts as straight
#: The slots of the packed ``task`` vector (:func:`task_params`) that ``control_step`` reads.
TASK_R_MINUS, TASK_R_PLUS, TASK_Z_LANE, TASK_Z_OUT, TASK_STRAIGHT = range(5)


def task_params(
    r_minus: float, r_plus: float, z_lane: float, z_out: float, straight_deg: float
) -> np.ndarray:
    """The lane [m] and the reward (z inside the lane, z out of it, the straight band [deg]) packed for
    ``control_step``, in the order of the ``TASK_*`` slots."""
    return np.array([r_minus, r_plus, z_lane, z_out, straight_deg], dtype=np.float64)


@njit(cache=True)
def reward(
    r: float, steer_deg: float, r_minus: float, r_plus: float, z_lane: float, z_out: float, straight: float
):
    """The paper's reward z (section 4) and whether the step is a failure.

    z = z_lane if r− < r < r+ and |a| ≤ 5°; z_out if r ≤ r− or r ≥ r+ (a failure); 0 otherwise.
    r is the perceived distance to the wall [m], a the steering [deg].
    """
    if r <= r_minus or r >= r_plus:
        return z_out, True
    if abs(steer_deg) <= straight:
        return z_lane, False
    return 0.0, False


@njit(cache=True)
def perceive(
    x: float,
    y: float,
    heading: float,
    segs: np.ndarray,
    use_grid: bool,
    radius: float,
    grid: np.ndarray,
    origin: np.ndarray,
    scratch: np.ndarray,
    sense_params: np.ndarray,
    grid_params: np.ndarray,
    off: np.ndarray,
    normal_noise: np.ndarray,
    uniform_noise: np.ndarray,
    sonar: np.ndarray,
    infrared: np.ndarray,
    sectors: np.ndarray,
    ideal_range: float,
) -> None:
    """Sense at a pose and write the 16 sector distances [m] (grid, or exact ray casting when ideal)."""
    if not use_grid:
        ideal_sectors(x, y, heading, segs, ideal_range, sectors)
        return
    h = grid_params[GRID_CELL]
    ix = math.floor(x / h)
    iy = math.floor(y / h)
    grid_shift(grid, ix - origin[0], iy - origin[1], scratch)
    origin[0] = ix
    origin[1] = iy
    cx = (ix + 0.5) * h
    cy = (iy + 0.5) * h
    sense(x, y, heading, segs, sense_params, normal_noise, uniform_noise, sonar, infrared)
    grid_update(
        grid, x, y, heading, cx, cy, radius, sonar, infrared, sense_params[SONAR_MAX], sense_params[IR_MAX],
        sense_params[SONAR_HALF_CONE], grid_params,
        off, sectors,
    )  # fmt: skip


@njit(cache=True)
def control_step(
    pose: np.ndarray,
    steer_deg: float,
    segs: np.ndarray,
    step_length: float,
    radius: float,
    use_grid: bool,
    grid: np.ndarray,
    origin: np.ndarray,
    scratch: np.ndarray,
    sense_params: np.ndarray,
    grid_params: np.ndarray,
    off: np.ndarray,
    normal_noise: np.ndarray,
    uniform_noise: np.ndarray,
    sonar: np.ndarray,
    infrared: np.ndarray,
    sectors: np.ndarray,
    touch: np.ndarray,
    ideal_range: float,
    task: np.ndarray,
):
    """One control step. ``pose`` (x, y, heading) is updated in place; ``sectors`` holds the new dist_i.

    ``task`` = (r−, r+, z_lane, z_out, straight_deg) (:func:`task_params`, slots ``TASK_*``). Returns
    (z, failure, collided, r, true_distance) where r and true_distance [m] describe the situation the
    action led to (the one z judges). On a failure (paper, section 4: the robot "stops, moves back to
    return inside") the robot backs up to its position before the move, keeping the heading it turned
    to, and senses again there. Backing up
    returns inside only if the robot was inside before the move: from a situation already out of the
    lane (seen so after a back-off, as the grid integrates new readings) it moves on, so that the
    reflexes can bring it back instead of failing at the same spot for ever.
    """
    x0 = pose[0]
    y0 = pose[1]
    r0 = sectors[0]  # the perceived r of the situation the action was chosen in
    for s in range(1, N_SECTORS):
        r0 = min(r0, sectors[s])
    was_inside = task[TASK_R_MINUS] < r0 < task[TASK_R_PLUS]
    x, y, h, collided, contact = move(x0, y0, pose[2], math.radians(steer_deg), step_length, radius, segs)
    tactile(contact, h, touch)
    perceive(
        x, y, h, segs, use_grid, radius, grid, origin, scratch, sense_params, grid_params,
        off, normal_noise[0], uniform_noise[0], sonar, infrared, sectors, ideal_range,
    )  # fmt: skip
    if collided and use_grid:
        hh = grid_params[GRID_CELL]
        grid_mark(
            grid, (origin[0] + 0.5) * hh, (origin[1] + 0.5) * hh,
            x + radius * math.cos(contact), y + radius * math.sin(contact), grid_params,
        )  # fmt: skip
    r = sectors[0]
    for s in range(1, N_SECTORS):
        r = min(r, sectors[s])
    true_distance = nearest_distance(x, y, segs)
    z, failure = reward(
        r,
        steer_deg,
        task[TASK_R_MINUS],
        task[TASK_R_PLUS],
        task[TASK_Z_LANE],
        task[TASK_Z_OUT],
        task[TASK_STRAIGHT],
    )
    if failure and was_inside:
        x = x0
        y = y0
        perceive(
            x, y, h, segs, use_grid, radius, grid, origin, scratch, sense_params, grid_params,
            off, normal_noise[1], uniform_noise[1], sonar, infrared, sectors,
            ideal_range,
        )  # fmt: skip
    pose[0] = x
    pose[1] = y
    pose[2] = h
    return z, failure, collided, r, true_distance
