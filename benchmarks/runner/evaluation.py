"""The deterministic evaluation of a run's final policy, on seeds never used in training."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from benchmarks.runner.agents import import_envs
from benchmarks.runner.recorder import WALLFOLLOW_COLUMNS, read_columns

__all__ = ["ENV_EPISODE", "evaluate", "observation_filter"]


def observation_filter(model) -> Callable[[np.ndarray], np.ndarray] | None:
    """The training env's ``VecNormalize`` observation normalisation, frozen (its statistics no longer
    updated), for evaluating a model that learned on normalised observations; None without one."""
    from stable_baselines3.common.vec_env import VecNormalize, unwrap_vec_normalize

    env = model.get_env()
    norm = unwrap_vec_normalize(env) if env is not None else None
    if not isinstance(norm, VecNormalize):
        return None
    norm.training = False
    return norm.normalize_obs


#: The ``info`` key of the env's own episode statistics in :func:`evaluate` (gymnasium's
#: ``RecordEpisodeStatistics`` under the agent's wrappers).
ENV_EPISODE = "env_episode"


def evaluate(
    model,
    env_id: str,
    seeds: list[int],
    env_kwargs=(),
    wrapper=None,
    columns: tuple[tuple[str, str, bool], ...] = WALLFOLLOW_COLUMNS,
) -> list[dict[str, Any]]:
    """Deterministic evaluation: one episode per seed, actions from ``model.predict(deterministic=True)``
    on ``gymnasium.make(env_id, **env_kwargs)`` (wrapped by ``wrapper`` when the agent includes one, as
    residual SAC's correction of the reflex does; the observations normalised with the training env's
    frozen ``VecNormalize`` statistics when it had one). The return is the env's own reward summed over
    its steps, recorded under the agent's wrappers (one of which may change the learner's reward, as
    ``sb3_cq.AffineReward`` does). Never changes the model (the algorithm contract: predict() learns
    nothing)."""
    import gymnasium as gym

    import_envs()
    out = []
    env = gym.wrappers.RecordEpisodeStatistics(gym.make(env_id, **dict(env_kwargs)), stats_key=ENV_EPISODE)
    if wrapper is not None:
        env = wrapper(env)
    normalize = observation_filter(model)
    for k, seed in enumerate(seeds):
        obs, _ = env.reset(seed=seed)
        done, info = False, {}
        while not done:
            action, _ = model.predict(normalize(obs) if normalize else obs, deterministic=True)
            if isinstance(env.action_space, gym.spaces.Discrete):
                action = int(np.asarray(action).reshape(()))
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        reward = float(info[ENV_EPISODE]["r"])
        row = {"eval_episode": k, "eval_seed": int(seed), "reward": reward, **read_columns(info, columns)}
        out.append(row)
    env.close()
    return out
