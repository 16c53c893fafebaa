"""The agent of a run on a wallfollow env: the model (CAQ, an SB3 baseline, or the reflex alone), its
training env, and how :func:`benchmarks.runner.execution.execute_run` reads its episodes.

The pieces a Gymnasium task's agent shares (:mod:`benchmarks.runner.gym_agents`) are here too:
:class:`Agent`, :class:`ReflexModel`, :func:`wrapper_of` (residual SAC's correction of the reflex).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.runner.recorder import WALLFOLLOW_COLUMNS
from benchmarks.runner.specs import Phase, RunSpec
from benchmarks.runner.zoo import preprocess_like_zoo

__all__ = [
    "Agent",
    "ReflexModel",
    "import_envs",
    "is_gym_task",
    "reflex_of",
    "wallfollow_agent",
    "wrapper_of",
]


def import_envs() -> None:
    """Register the wallfollow env ids (importing ``wallfollow`` does)."""
    import wallfollow  # noqa: F401  (registers the env ids)


def is_gym_task(env_id: str) -> bool:
    """A standard Gymnasium task (one with a safety count), not one of the wallfollow envs."""
    from benchmarks.runner.safety import SAFETY

    return env_id in SAFETY


def reflex_of(env):
    """The reflex an agent starts from: the wallfollow env's own ``reflex``, or the one sb3_cq ships
    for a Gymnasium task (``sb3_cq.reflex_for``)."""
    own = getattr(env.unwrapped, "reflex", None)
    if own is not None:
        return own
    from sb3_cq import reflex_for

    return reflex_for(env.unwrapped.spec.id)


def _residual_scale(spec: RunSpec) -> float:
    from sb3_cq.wrappers.residual import DEFAULT_SCALE

    return float(dict(spec.extra).get("residual_scale", DEFAULT_SCALE))


def _wrap_residual(env, scale: float):
    """Residual SAC's env: SAC's action is a correction of the reflex (residual learning)."""
    from sb3_cq.wrappers.residual import ResidualReflexWrapper

    return ResidualReflexWrapper(env, reflex_of(env), scale=scale)


def wrapper_of(spec: RunSpec):
    """The gymnasium wrapper that is part of the agent (training and evaluation envs), or None."""
    if spec.algo != "residual_sac":
        return None
    return functools.partial(_wrap_residual, scale=_residual_scale(spec))


def _make_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs=(), wrapper=None):
    from stable_baselines3.common.env_util import make_vec_env

    import_envs()
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=dict(env_kwargs), wrapper_class=wrapper)


def _build_model(spec: RunSpec, env):
    kwargs = spec.kwargs()
    if spec.algo == "caq":
        from sb3_cq import ContinuousActionQ

        policy = kwargs.pop("policy", "ITPMPolicy")  # the zoo's tuned settings name it
        return ContinuousActionQ(policy, env, seed=spec.seed, verbose=0, **kwargs)
    from stable_baselines3 import DQN, PPO, SAC

    cls = {"dqn": DQN, "ppo": PPO, "sac": SAC, "residual_sac": SAC}[spec.algo]
    policy = kwargs.pop("policy", "MlpPolicy")
    return cls(policy, env, seed=spec.seed, verbose=0, device="cpu", **preprocess_like_zoo(kwargs))


class ReflexModel:
    """The reflex-only agent behind the ``predict`` interface (:func:`reflex_of` its env)."""

    def __init__(self, env) -> None:
        self.env = env
        self.reflex = reflex_of(env.envs[0])
        self.num_timesteps = 0

    def predict(self, obs, deterministic: bool = True):
        action = self.reflex(obs)
        return np.asarray(action), None

    def set_env(self, env) -> None:
        self.env = env
        self.reflex = reflex_of(env.envs[0])

    def learn(self, total_timesteps: int, callback, reset_num_timesteps: bool = True):
        """No learning: drive the env with the reflex and feed the same callback."""
        env = self.env
        obs = env.reset()
        callback.init_callback(self)  # type: ignore[arg-type]
        callback.on_training_start(locals(), globals())
        for _ in range(total_timesteps):
            actions, _ = self.predict(obs)
            if env.action_space.shape == ():
                actions = np.asarray(actions).reshape(env.num_envs)
            else:
                actions = np.asarray(actions).reshape(env.num_envs, *env.action_space.shape)
            new_obs, rewards, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs
            callback.update_locals({"rewards": rewards, "dones": dones, "infos": infos})
            if not callback.on_step():
                break
            obs = new_obs
        callback.on_training_end()
        return self

    # SB3's BaseCallback.init_callback reads these
    def get_env(self):
        return self.env

    logger = None


@dataclass
class Agent:
    """What :func:`execute_run` learns and evaluates: the model, its training env, and how to read it.

    :param model: an SB3-style model (``learn``, ``predict``, ``set_env``, ``num_timesteps``)
    :param env: the training VecEnv of the first phase
    :param make_env: the training VecEnv of a later phase (phase, its index)
    :param wrapper: the gymnasium wrapper of every env of the run, the evaluation env's included (the
        agent's own part, e.g. a residual correction, and a task's safety counter), or None
    :param columns: what each episode records (:data:`WALLFOLLOW_COLUMNS`, or a task's safety counts)
    :param monitor_reward: episode returns from the ``Monitor`` (the env's reward, not a normalised one)
    """

    model: Any
    env: Any
    make_env: Callable[[Phase, int], Any]
    wrapper: Callable | None = None
    columns: tuple[tuple[str, str, bool], ...] = WALLFOLLOW_COLUMNS
    monitor_reward: bool = False


def wallfollow_agent(spec: RunSpec) -> Agent:
    wrapper = wrapper_of(spec)

    def make_env(phase: Phase, index: int):
        return _make_vec_env(phase.env_id, spec.n_envs, spec.seed + 100 * index, phase.env_kwargs, wrapper)

    env = make_env(spec.phases[0], 0)
    model = ReflexModel(env) if spec.algo == "reflex" else _build_model(spec, env)
    return Agent(model, env, make_env, wrapper)
