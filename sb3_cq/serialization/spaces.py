"""The check that a loaded model's spaces are the environment's."""

from __future__ import annotations

import gymnasium as gym

from sb3_cq.serialization.errors import SpaceMismatchError

__all__ = ["check_spaces_match"]


def check_spaces_match(
    saved_observation_space: gym.spaces.Space,
    saved_action_space: gym.spaces.Space,
    observation_space: gym.spaces.Space,
    action_space: gym.spaces.Space,
) -> None:
    """Raise SpaceMismatchError naming the space that differs between a model file and an environment."""
    for which, saved, given in (
        ("observation", saved_observation_space, observation_space),
        ("action", saved_action_space, action_space),
    ):
        if saved != given:
            raise SpaceMismatchError(
                f"the model's {which} space {saved} does not match the environment's {which} space {given}"
            )
