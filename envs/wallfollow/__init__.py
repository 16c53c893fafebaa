"""wallfollow: Gymnasium environments of a simulated Nomad-200-like wall-following robot.

Importing the package registers four ids (250 steps per episode through TimeLimit):

- ``WallFollowing-v1``: the room, steering as Box(-1, 1, (1,), float32) → −30°..+30°;
- ``WallFollowingDiscrete-v1``: the room, Discrete(5): −30°, −15°, 0°, +15°, +30°;
- ``WallFollowingFurnished-v1`` / ``WallFollowingFurnishedDiscrete-v1``: the room with shelves and tables.

The v1 ids are the paper's regime (the calibrated "paper" reflex, reflexes acting after a failure). The
four ``-v0`` ids of the first release (the "safe" reflex, no recovery) stay registered, unchanged, for
reproducing the first round's results (``LEGACY_ENV_IDS``); see the env's Version History.
"""

from importlib.metadata import PackageNotFoundError, version

from gymnasium.envs.registration import register, registry

from wallfollow.env import WallFollowingEnv
from wallfollow.episodes import run_reflex_episode
from wallfollow.reflex import REFLEXES, PaperReflex, WallFollowingReflex
from wallfollow.world.arena import Arena, ArenaError, load_arena, shipped_arenas

try:  # one source: pyproject.toml's version, read back from the installed distribution's metadata
    __version__ = version("sb3-cq")
except PackageNotFoundError:  # a source tree put on sys.path without installing it
    __version__ = "0+unknown"

__all__ = [
    "ENV_IDS",
    "LEGACY_ENV_IDS",
    "REFLEXES",
    "Arena",
    "ArenaError",
    "PaperReflex",
    "WallFollowingEnv",
    "WallFollowingReflex",
    "load_arena",
    "run_reflex_episode",
    "shipped_arenas",
]

MAX_EPISODE_STEPS = 250  # the paper's episode length

_WORLDS = {
    "WallFollowing": {"arena": "room", "continuous": True},
    "WallFollowingDiscrete": {"arena": "room", "continuous": False},
    "WallFollowingFurnished": {"arena": "furnished", "continuous": True},
    "WallFollowingFurnishedDiscrete": {"arena": "furnished", "continuous": False},
}
#: The current ids (the paper's regime) -> their constructor kwargs.
ENV_IDS = {
    f"{name}-v1": {**kwargs, "reflex": "paper", "reflex_recovery": True} for name, kwargs in _WORLDS.items()
}
#: The first release's ids, unchanged: the safe reflex and no recovery after a failure.
LEGACY_ENV_IDS = {
    f"{name}-v0": {**kwargs, "reflex": "safe", "reflex_recovery": False} for name, kwargs in _WORLDS.items()
}

for _env_id, _kwargs in {**LEGACY_ENV_IDS, **ENV_IDS}.items():
    if _env_id not in registry:  # idempotent: re-importing must not warn
        register(
            id=_env_id,
            entry_point="wallfollow.env:WallFollowingEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs=dict(_kwargs),
        )
