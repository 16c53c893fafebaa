"""How a run of the ``gym-tasks`` suite builds its agent on a standard Gymnasium task.

- SB3's SAC, TD3, PPO and DQN (and residual SAC, SAC's settings) go through RL Zoo's own
  ``ExperimentManager``: its reading of the entry (``RunSpec.hyperparams``, the installed rl_zoo3's YAML
  entry as it is), its preprocessing (schedules, ``policy_kwargs`` strings, ``normalize``, action noise,
  ``env_wrapper``) and its ``create_envs`` (``n_envs``, ``VecNormalize`` with the algorithm's γ), so
  nothing of the zoo is re-implemented here; the model is built as ``ExperimentManager.setup_experiment``
  builds it. The settings are read by :mod:`benchmarks.runner.zoo`.
- CAQ is ``ContinuousActionQ(env=..., seed=s, **sb3_cq.zoo.hyperparameters("caq", id, conf))`` on the env
  wrapped by ``sb3_cq.zoo.wrap_env(env, "caq", id, conf)`` (the entry's RL-Zoo ``env_wrapper``).
- The reflex alone drives the env with ``sb3_cq.reflex_for(id)``.

Every env of a run (each of a VecEnv's, and the evaluation env) carries a
:class:`benchmarks.runner.safety.SafetyCounter` under the agent's own wrappers; episode returns are the
``Monitor``'s (the env's reward, also when the learner sees a normalised one).
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import io
import tempfile
from collections.abc import Callable
from typing import Any

import gymnasium as gym

from benchmarks.runner.agents import Agent, ReflexModel, wrapper_of
from benchmarks.runner.safety import SafetyCounter, episode_columns
from benchmarks.runner.specs import Phase, RunSpec
from benchmarks.runner.zoo import ZOO_ALGOS, rl_zoo_file, wrap_caq

__all__ = ["gym_agent"]


def _compose(*wrappers: Callable | None) -> Callable[[gym.Env], gym.Env]:
    """One wrapper applying ``wrappers`` in order (the first innermost), skipping the None ones."""
    chain = [w for w in wrappers if w is not None]

    def wrap(env: gym.Env) -> gym.Env:
        for w in chain:
            env = w(env)
        return env

    return wrap


def _zoo_model(spec: RunSpec, wrapper: Callable[[gym.Env], gym.Env]) -> tuple[Any, Any]:
    """(model, training VecEnv) built as ``ExperimentManager.setup_experiment`` builds them, with
    ``wrapper`` applied after the entry's own ``env_wrapper`` (none of the entries used here has one)."""
    from rl_zoo3.exp_manager import ExperimentManager
    from rl_zoo3.utils import ALGOS

    algo = ZOO_ALGOS[spec.algo]
    phase = spec.phases[0]
    with tempfile.TemporaryDirectory() as logs, contextlib.redirect_stdout(io.StringIO()):
        manager = ExperimentManager(
            argparse.Namespace(),
            algo,
            phase.env_id,
            logs,
            n_timesteps=phase.steps,
            eval_freq=-1,
            hyperparams=spec.kwargs(),
            env_kwargs=dict(phase.env_kwargs),
            seed=spec.seed,
            verbose=0,
            device="cpu",
            config=str(rl_zoo_file(spec.algo)),
        )
        raw, saved = manager.read_hyperparameters()
        hyperparams, env_wrapper, _, manager.vec_env_wrapper = manager._preprocess_hyperparams(raw)
        manager.env_wrapper = _compose(env_wrapper, wrapper)
        env = manager.create_envs(manager.n_envs, no_log=True)
        hyperparams = manager._preprocess_action_noise(hyperparams, saved, env)
        model = ALGOS[algo](env=env, seed=spec.seed, verbose=0, device="cpu", **hyperparams)
    return model, env


def _caq_model(spec: RunSpec, wrapper: Callable[[gym.Env], gym.Env]) -> tuple[Any, Any]:
    from stable_baselines3.common.env_util import make_vec_env

    from sb3_cq import ContinuousActionQ
    from sb3_cq.zoo import hyperparameters

    phase = spec.phases[0]
    env = make_vec_env(phase.env_id, n_envs=spec.n_envs, seed=spec.seed, wrapper_class=wrapper)
    conf = dict(spec.extra).get("conf")
    kwargs = {**hyperparameters("caq", phase.env_id, conf=conf), **spec.kwargs()}
    return ContinuousActionQ(env=env, seed=spec.seed, verbose=0, **kwargs), env


def gym_agent(spec: RunSpec) -> Agent:
    """The agent of ``spec`` on its Gymnasium task (one phase)."""
    from stable_baselines3.common.env_util import make_vec_env

    if len(spec.phases) != 1:
        raise ValueError(f"run {spec.run_id}: a Gymnasium task's run has one phase, got {len(spec.phases)}")
    env_id = spec.phases[0].env_id
    own: Callable | None = (
        functools.partial(wrap_caq, env_id=env_id, conf=dict(spec.extra).get("conf"))
        if spec.algo == "caq"
        else wrapper_of(spec)  # residual SAC's correction of the reflex, else None
    )
    wrapper = _compose(SafetyCounter, own)
    if spec.algo in ZOO_ALGOS:
        model, env = _zoo_model(spec, wrapper)
    elif spec.algo == "caq":
        model, env = _caq_model(spec, wrapper)
    else:  # the reflex alone
        env = make_vec_env(env_id, n_envs=spec.n_envs, seed=spec.seed, wrapper_class=wrapper)
        model = ReflexModel(env)

    def no_later_phase(phase: Phase, index: int) -> Any:
        raise ValueError(f"run {spec.run_id}: a Gymnasium task's run has one phase")

    columns = tuple((c, c, True) for c in episode_columns(env_id))
    return Agent(model, env, no_later_phase, wrapper, columns, monitor_reward=True)
