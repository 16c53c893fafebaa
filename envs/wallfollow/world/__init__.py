"""The simulator world: geometry, arenas, robot kinematics, range and tactile sensors, occupancy grid.

No task knowledge lives here (no lane, reward or reflex): that is the ``wallfollow`` package above it.
"""

from wallfollow.world.arena import Arena, ArenaError, Obstacle, load_arena, shipped_arenas
from wallfollow.world.grid import GridSpec
from wallfollow.world.robot import RobotSpec
from wallfollow.world.sensors import SensorSpec

__all__ = [
    "Arena",
    "ArenaError",
    "GridSpec",
    "Obstacle",
    "RobotSpec",
    "SensorSpec",
    "load_arena",
    "shipped_arenas",
]
