"""Property-based tests of the environment (hypothesis): any valid action sequence is safe and well-formed."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from wallfollow import ENV_IDS

_ENVS: dict[tuple[str, str], gym.Env] = {}


def get_env(env_id: str, sensing: str) -> gym.Env:
    """One env per (id, sensing), reused across examples: every example starts with reset(seed=...)."""
    key = (env_id, sensing)
    if key not in _ENVS:
        _ENVS[key] = gym.make(env_id, sensing=sensing).unwrapped
    return _ENVS[key]


@settings(max_examples=60, deadline=None)
@given(
    env_id=st.sampled_from(list(ENV_IDS)),
    sensing=st.sampled_from(["grid", "ideal"]),
    seed=st.integers(0, 2**31 - 1),
    data=st.data(),
)
def test_any_valid_actions_keep_the_body_free_and_observations_in_space(env_id, sensing, seed, data):
    env = get_env(env_id, sensing)
    if env.continuous:
        action = st.floats(-1.0, 1.0, width=32).map(lambda v: np.array([v], dtype=np.float32))
    else:
        action = st.integers(0, 4)
    actions = data.draw(st.lists(action, min_size=1, max_size=120))
    obs, info = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    radius = env.robot.radius
    for a in actions:
        obs, z, terminated, truncated, info = env.step(a)
        x, y, _ = info["pose"]
        # the body never overlaps a wall or an obstacle, the centre stays in the free space
        assert env.arena.clearance(x, y) >= radius - 1e-9
        assert bool(env.arena.is_free(x, y))
        assert info["true_distance"] >= radius - 1e-9
        assert env.observation_space.contains(obs)
        assert z in (0.1, 0.0, -3.0) and not terminated and not truncated
        assert np.isfinite(info["distance"]) and env.action_space.contains(info["reflex_action"])
