"""wallfollow: Gymnasium environments of a simulated Nomad-200-like wall-following robot.

Importing the package registers four ids (250 steps per episode through TimeLimit):

- ``WallFollowing-v0``: the room, steering as Box(-1, 1, (1,), float32) → −30°..+30°;
- ``WallFollowingDiscrete-v0``: the room, Discrete(5): −30°, −15°, 0°, +15°, +30°;
- ``WallFollowingFurnished-v0`` / ``WallFollowingFurnishedDiscrete-v0``: the room with shelves and tables.
"""

from gymnasium.envs.registration import register, registry

from wallfollow.env import WallFollowingEnv
from wallfollow.reflex import WallFollowingReflex
from wallfollow.world.arena import Arena, ArenaError, load_arena, shipped_arenas

__version__ = "0.1.0"
__all__ = [
    "ENV_IDS",
    "Arena",
    "ArenaError",
    "WallFollowingEnv",
    "WallFollowingReflex",
    "load_arena",
    "shipped_arenas",
]

MAX_EPISODE_STEPS = 250  # the paper's episode length

ENV_IDS = {
    "WallFollowing-v0": {"arena": "room", "continuous": True},
    "WallFollowingDiscrete-v0": {"arena": "room", "continuous": False},
    "WallFollowingFurnished-v0": {"arena": "furnished", "continuous": True},
    "WallFollowingFurnishedDiscrete-v0": {"arena": "furnished", "continuous": False},
}

for _env_id, _kwargs in ENV_IDS.items():
    if _env_id not in registry:  # idempotent: re-importing must not warn
        register(
            id=_env_id,
            entry_point="wallfollow.env:WallFollowingEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs=dict(_kwargs),
        )
