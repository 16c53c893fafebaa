"""A named error when a ``SubprocVecEnv`` worker dies while learning, instead of a raw pipe error.

When one of SB3's ``SubprocVecEnv`` worker processes is killed, the next ``step()`` raises whatever the
pipe raises: ``BrokenPipeError`` (sending the actions) or ``EOFError`` (reading the results), which names
neither the worker nor what to do. :func:`step_vec_env` steps a VecEnv and turns those into a
:class:`DeadWorkerError` naming the dead worker(s) and their exit codes. It is raised from the VecEnv step
itself, before anything of that step reaches the learner, so the map is as the last completed step left it:
``model.set_env(new_env)`` then ``model.learn(n, reset_num_timesteps=False)`` continues learning (each
robot starts a new episode). :class:`WorkerGuard` wraps a VecEnv so that its own ``step()`` does this, for
any algorithm: ``ContinuousActionQ("ITPMPolicy", WorkerGuard(SubprocVecEnv(...)))``.

With ``start_method="fork"`` SB3's ``SubprocVecEnv`` may instead hang in ``recv`` when a worker dies (the
other forked workers inherit the dead worker's pipe end and keep it open, so no end of file arrives):
nothing here can see that. SB3's default start method is ``forkserver`` (``spawn`` where there is none),
which raises instead of hanging.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import SubprocVecEnv, VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

__all__ = ["PIPE_ERRORS", "DeadWorkerError", "WorkerGuard", "close_vec_env", "dead_workers", "step_vec_env"]

#: What SubprocVecEnv's pipes raise when the worker at their other end is gone.
PIPE_ERRORS = (BrokenPipeError, EOFError, ConnectionResetError)


class DeadWorkerError(RuntimeError):
    """A ``SubprocVecEnv`` worker process died: the VecEnv cannot step any more (the learner is intact).

    :param workers: ``(index, exit code)`` of each dead worker (exit code -9: killed by SIGKILL)
    :param cause: the pipe error SB3 raised
    """

    def __init__(self, workers: list[tuple[int, int | None]], cause: BaseException) -> None:
        self.workers = workers
        named = ", ".join(f"{index} (exit code {code})" for index, code in workers) or "unknown"
        super().__init__(
            f"SubprocVecEnv worker(s) {named} died during step() ({type(cause).__name__}: {cause}). The"
            " VecEnv cannot be used any more: close it with sb3_cq.caq.vec_workers.close_vec_env(env)"
            " (its own"
            " close() raises a pipe error too) and make a new one. The model is consistent (the"
            " failed step never reached it): model.set_env(new_env) then model.learn(n,"
            " reset_num_timesteps=False) continues learning, each env starting a new episode."
        )


def _subproc(env: VecEnv) -> SubprocVecEnv | None:
    """The SubprocVecEnv inside ``env`` (under any VecEnvWrappers), or None."""
    while isinstance(env, VecEnvWrapper):
        env = env.venv
    return env if isinstance(env, SubprocVecEnv) else None


def dead_workers(env: VecEnv) -> list[tuple[int, int | None]]:
    """``(index, exit code)`` of every worker process of ``env``'s SubprocVecEnv that is no longer alive
    (none for another VecEnv)."""
    subproc = _subproc(env)
    if subproc is None:
        return []
    dead = []
    for index, process in enumerate(subproc.processes):
        process.join(timeout=0)  # reap it, so that exitcode is set
        if process.exitcode is not None:
            dead.append((index, process.exitcode))
    return dead


def _named(env: VecEnv, call: Any, *args: Any) -> Any:
    """``call(*args)``, with a :class:`DeadWorkerError` instead of a pipe error when a worker of ``env``
    died (a pipe error whose cause is not a dead worker is raised unchanged)."""
    try:
        return call(*args)
    except PIPE_ERRORS as error:
        workers = dead_workers(env)
        if not workers:
            raise
        raise DeadWorkerError(workers, error) from error


def step_vec_env(env: VecEnv, actions: np.ndarray) -> VecEnvStepReturn:
    """``env.step(actions)``, with a :class:`DeadWorkerError` instead of a pipe error when a worker died.

    :param env: any VecEnv (only a SubprocVecEnv, possibly wrapped, has workers to name)
    :param actions: the actions, one per env
    :return: what ``env.step`` returns
    :raises DeadWorkerError: a worker process is gone (a pipe error whose cause is not a dead worker is
        raised unchanged)
    """
    return _named(env, env.step, actions)


def close_vec_env(env: VecEnv) -> None:
    """``env.close()``, also when a SubprocVecEnv worker died: SB3's ``close()`` then raises a pipe error
    (it sends "close" to every worker); the workers still alive are terminated instead.

    :param env: any VecEnv
    """
    try:
        env.close()
    except PIPE_ERRORS:
        subproc = _subproc(env)
        if subproc is None:
            raise
        for process in subproc.processes:
            if process.is_alive():
                process.terminate()
            process.join(timeout=10)
        for remote in subproc.remotes:
            remote.close()
        subproc.closed = True


class WorkerGuard(VecEnvWrapper):
    """A VecEnv whose ``step()`` and ``reset()`` raise :class:`DeadWorkerError` when a worker died.

    :param venv: the VecEnv to guard (a SubprocVecEnv, or a wrapper of one)
    """

    def step_async(self, actions: np.ndarray) -> None:
        _named(self.venv, self.venv.step_async, actions)

    def step_wait(self) -> VecEnvStepReturn:
        return _named(self.venv, self.venv.step_wait)

    def reset(self) -> Any:
        return _named(self.venv, self.venv.reset)

    def close(self) -> None:
        close_vec_env(self.venv)
