"""Several robots, one map: ContinuousActionQ with a VecEnv of n_envs > 1 (one shared map, one current pair
and trace set per env, transitions applied in env order)."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import wallfollow  # noqa: F401
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv
from table1 import learner_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.td import TDLearner

ENV = "wallfollow:WallFollowing-v1"  # imports wallfollow in SubprocVecEnv's workers too
STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]


def _digest(model: ContinuousActionQ) -> str:
    itpm = model.policy.itpm
    data = itpm.positions.tobytes() + itpm.q_values.tobytes() + itpm.traces.tobytes()
    return hashlib.sha256(data).hexdigest()


def _model(n_envs: int, vec_env_cls=None, seed: int = 0, **kwargs) -> ContinuousActionQ:
    ideal = {"sensing": "ideal"}
    env = make_vec_env(ENV, n_envs=n_envs, seed=seed, vec_env_cls=vec_env_cls, env_kwargs=ideal)
    return ContinuousActionQ("ITPMPolicy", env, seed=seed, **kwargs)


def test_four_robots_learn_into_one_map():
    model = _model(4).learn(2000)
    assert model.num_timesteps == 2000  # env steps: 500 vector steps of 4
    assert len(model.ep_info_buffer) == 8  # 4 robots x 2 episodes of 250 steps
    learner = model.policy.learner
    assert learner.n_robots == 4
    units = {robot.pair.unit for robot in learner.robots}
    assert len(units) > 1 and all(0 <= u < model.policy.itpm.n_units for u in units)


def test_same_seed_and_n_envs_same_run_dummy_or_subproc():
    a = _model(3).learn(900)
    b = _model(3).learn(900)
    c = _model(3, vec_env_cls=SubprocVecEnv).learn(900)
    c.env.close()
    assert _digest(a) == _digest(b) == _digest(c)
    assert _digest(_model(2).learn(900)) != _digest(a)


def test_save_load_resume_exactly_with_four_envs(tmp_path):
    straight = _model(4).learn(2000)
    half = _model(4).learn(1000)
    half.save(tmp_path / "m.zip")
    resumed = ContinuousActionQ.load(tmp_path / "m.zip", env=half.get_env(), force_reset=False)
    assert resumed.policy.learner.n_robots == 4
    resumed.learn(1000, reset_num_timesteps=False)
    assert _digest(resumed) == _digest(straight)
    obs = straight.get_env().reset()
    assert np.array_equal(straight.predict(obs)[0], resumed.predict(obs)[0])


def test_each_robot_has_its_own_traces_and_pair_on_a_shared_map():
    learner = TDLearner(2, STEER, reflex_index=lambda x: 2, seed=0, **learner_kwargs(receptive_field=0.1))
    learner.set_n_robots(2)
    learner.start(np.array([0.0, 0.0]))  # robot 0: unit 0
    learner.use_robot(1)
    assert learner.unit == -1 and not learner.itpm.traces.any()  # robot 1 has not started
    learner.start(np.array([1.0, 0.0]))  # robot 1 inserts unit 1 into the shared map
    assert learner.itpm.n_units == 2 and learner.unit == 1
    assert learner.itpm.traces[0].sum() == 0.0  # robot 1 never acted from unit 0
    learner.use_robot(0)
    assert learner.unit == 0 and learner.itpm.traces[1].sum() == 0.0  # nor robot 0 from unit 1
    delta = learner.step(0.1, np.array([0.01, 0.0]))  # robot 0's TD error reaches its own pair only
    q = learner.itpm.q_values
    assert q[1, 2] == 3.0 and q[0, 2] == pytest.approx(3.0 + 0.1 * delta)
    learner.use_robot(1)
    assert learner.unit == 1 and learner.itpm.traces[1, 2] == 1.0
