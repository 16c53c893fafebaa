"""The local occupancy grid and its 16 sector distances against known geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from env_helpers import CORRIDOR, box, write_arena
from wallfollow import WallFollowingEnv
from wallfollow.world.grid import GridSpec, grid_shift, ideal_sectors

CELL = 0.15  # [m]


def settled(path, x, y, heading, scans=6, **kwargs):
    """An env with noiseless sensors, the robot standing at (x, y, heading) for a few scans."""
    env = WallFollowingEnv(arena=path, sensor_noise=False, **kwargs)
    env.reset(seed=0)
    env.pose[:] = (x, y, heading)
    env.grid[:] = 0.0
    for _ in range(scans):
        env._perceive()
    return env


@pytest.mark.parametrize("heading", [0.0, math.radians(10), math.radians(-15), math.pi])
def test_side_sectors_see_the_corridor_walls(tmp_path, heading):
    path = write_arena(tmp_path, CORRIDOR, name="corridor")
    env = settled(path, 5.03, 0.8, heading)
    d = env.sector_distances
    # sectors are numbered counter-clockwise from ahead: 4 is left, 12 right; both walls are 0.8 m away
    for s in (4, 12):
        assert d[s] == pytest.approx(0.8, abs=CELL)
    # r = min dist_i is the distance to the nearest wall, within a cell
    assert d.min() == pytest.approx(0.8, abs=CELL)
    # ahead and behind: the long walls enter those sectors only far off (or not within the grid)
    exact = np.zeros(16)
    ideal_sectors(5.03, 0.8, heading, env._segs, 33 * CELL / 2, exact)
    for s in (0, 8):
        assert d[s] >= exact[s] - 2 * CELL


def test_nearest_sector_points_at_the_wall(tmp_path):
    # a wall 0.7 m to the robot's left only: the nearest sector is 4 (left), give or take one
    path = write_arena(tmp_path, box(0.0, 0.0, 8.0, 6.0), name="room")
    env = settled(path, 4.0, 5.3, 0.0)  # heading east, the north wall 0.7 m to the left
    assert int(np.argmin(env.sector_distances)) in (3, 4, 5)
    env = settled(path, 4.0, 0.7, 0.0)  # the south wall 0.7 m to the right
    assert int(np.argmin(env.sector_distances)) in (11, 12, 13)


@pytest.mark.parametrize("x,y,heading", [(2.0, 1.0, 0.3), (6.1, 4.7, 2.0), (1.2, 3.3, -1.0)])
def test_grid_sectors_track_the_exact_sectors(tmp_path, x, y, heading):
    path = write_arena(tmp_path, box(0.0, 0.0, 8.0, 6.0), obstacles=[box(3.0, 2.0, 4.0, 3.0)], name="room")
    env = settled(path, x, y, heading, scans=8)
    exact = np.zeros(16)
    ideal_sectors(x, y, heading, env._segs, 33 * CELL / 2, exact)
    # r, the paper's lane variable, within a cell; each sector within two cells where a wall is in range
    assert env.sector_distances.min() == pytest.approx(exact.min(), abs=CELL)
    seen = exact < 2.0
    assert np.all(np.abs(env.sector_distances[seen] - exact[seen]) < 2 * CELL + 0.05)


def test_grid_moves_with_the_robot_and_forgets_what_leaves_it():
    g = np.arange(9.0).reshape(3, 3)
    grid_shift(g, 1, 0, np.zeros((3, 3)))  # the robot moved one cell along +x
    assert g.tolist() == [[3, 4, 5], [6, 7, 8], [0, 0, 0]]
    grid_shift(g, 0, -1, np.zeros((3, 3)))
    assert g.tolist() == [[0, 3, 4], [0, 6, 7], [0, 0, 0]]


def test_grid_integrates_and_forgets(tmp_path):
    # a wall seen for a while saturates at the clamp; a phantom obstacle in free space is forgotten
    path = write_arena(tmp_path, box(0.0, 0.0, 8.0, 6.0), name="room")
    env = settled(path, 4.0, 5.3, 0.0, scans=10)
    clamp = GridSpec().clamp
    assert env.grid.max() == pytest.approx(clamp)
    assert env.grid.min() == pytest.approx(-clamp)
    c = 33 // 2
    phantom = (c, c - 6)  # 0.9 m south of the robot, in free space seen by the south-facing sensors
    env.grid[phantom] = clamp
    env._perceive()
    assert env.grid[phantom] > 0  # still believed after one scan
    scans = 1
    while env.grid[phantom] > 0:
        env._perceive()
        scans += 1
    # clamped log-odds: forgotten after clamp / |log(0.3/0.7)| ≈ 4.1 free updates (sonar and infrared)
    assert scans <= math.ceil(clamp / abs(GridSpec().log_odds_free))
    # the wall north of the robot stays
    assert env.sector_distances[4] == pytest.approx(0.7, abs=CELL)


@pytest.mark.parametrize("kwargs", [{"size": 32}, {"size": 1}, {"cell": 0.0}, {"clamp": -1.0}])
def test_bad_grid_parameters_are_refused(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        GridSpec(**kwargs)
