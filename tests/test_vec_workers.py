"""A SubprocVecEnv worker killed mid-learn (issue 21, item 8): a named error, a consistent map, a resume."""

from __future__ import annotations

import hashlib
import os
import signal

import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from sb3_cq import ContinuousActionQ
from sb3_cq.caq.vec_workers import DeadWorkerError, WorkerGuard, close_vec_env, dead_workers, step_vec_env

ENV = "wallfollow:WallFollowing-v1"  # imports wallfollow in SubprocVecEnv's workers too


def _subproc(n_envs: int = 2, seed: int = 0) -> SubprocVecEnv:
    env = make_vec_env(
        ENV, n_envs=n_envs, seed=seed, vec_env_cls=SubprocVecEnv, env_kwargs={"sensing": "ideal"}
    )
    assert isinstance(env, SubprocVecEnv)
    return env


def _kill(env: SubprocVecEnv, index: int) -> None:
    process = env.processes[index]
    os.kill(process.pid, signal.SIGKILL)
    process.join(timeout=30)
    assert process.exitcode == -signal.SIGKILL


def _digest(model: ContinuousActionQ) -> str:
    itpm = model.policy.itpm
    return hashlib.sha256(
        itpm.positions.tobytes() + itpm.q_values.tobytes() + itpm.traces.tobytes()
    ).hexdigest()


class KillAt(BaseCallback):
    """Kills worker ``index`` after the update of vector step ``at``, remembering the map as it was then."""

    def __init__(self, env: SubprocVecEnv, at: int, index: int = 1) -> None:
        super().__init__()
        self.subproc, self.at, self.index = env, at, index
        self.calls = 0
        self.digest = ""

    def _on_step(self) -> bool:
        self.calls += 1
        if self.calls == self.at:
            self.digest = _digest(self.model)  # type: ignore[arg-type]
            _kill(self.subproc, self.index)
        return True


def test_a_killed_worker_gives_a_named_error_the_map_is_intact_and_learning_resumes():
    subproc = _subproc()
    model = ContinuousActionQ("ITPMPolicy", subproc, seed=0)  # a bare SubprocVecEnv: learn() names it
    killer = KillAt(subproc, at=50)
    with pytest.raises(
        DeadWorkerError, match=r"worker\(s\) 1 \(exit code -9\) died during step\(\)"
    ) as error:
        model.learn(1_000, callback=killer)
    assert error.value.workers == [(1, -9)]
    assert "model.set_env(new_env)" in str(error.value)
    assert isinstance(error.value.__cause__, (BrokenPipeError, EOFError, ConnectionResetError))
    assert _digest(model) == killer.digest  # the failed step never reached the map
    assert model.num_timesteps == 100  # 50 vector steps of 2
    close_vec_env(model.env)  # SubprocVecEnv.close() itself raises a pipe error now
    assert subproc.closed and not any(process.is_alive() for process in subproc.processes)
    fresh = _subproc(seed=1)
    model.set_env(WorkerGuard(fresh))
    model.learn(200, reset_num_timesteps=False)
    fresh.close()
    assert model.num_timesteps == 300
    assert np.isfinite(model.policy.itpm.q_values).all()


def test_step_vec_env_names_the_dead_worker_of_a_bare_subproc_vec_env():
    env = _subproc()
    env.reset()
    actions = np.zeros((2, 1), dtype=np.float32)
    step_vec_env(env, actions)
    _kill(env, 0)
    assert dead_workers(env) == [(0, -9)]
    with pytest.raises(DeadWorkerError, match=r"worker\(s\) 0 \(exit code -9\)"):
        step_vec_env(env, actions)
    with pytest.raises(BrokenPipeError):
        env.close()  # SB3's own close
    close_vec_env(env)
    assert env.closed and not any(process.is_alive() for process in env.processes)


def test_reset_through_the_guard_names_the_dead_worker_too():
    guard = WorkerGuard(_subproc())
    guard.reset()
    _kill(guard.venv, 1)  # type: ignore[arg-type]
    with pytest.raises(DeadWorkerError, match="worker"):
        guard.reset()
    guard.close()


class _BrokenPipeEnv(DummyVecEnv):
    def step_wait(self):
        raise BrokenPipeError("not a dead worker")


def test_a_pipe_error_without_a_dead_worker_is_raised_unchanged():
    env = _BrokenPipeEnv([lambda: __import__("gymnasium").make("Pendulum-v1")])
    env.reset()
    assert dead_workers(env) == []
    with pytest.raises(BrokenPipeError, match="not a dead worker"):
        step_vec_env(env, np.zeros((1, 1), dtype=np.float32))
    with pytest.raises(BrokenPipeError, match="not a dead worker"):
        WorkerGuard(env).step(np.zeros((1, 1), dtype=np.float32))
