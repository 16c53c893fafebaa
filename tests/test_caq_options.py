"""The opt-in options of ContinuousActionQ beyond the paper (defaults = the paper): hand-computed checks.

``observation_scale`` (the map measures x / s), ``other_q_fraction`` (a new unit's other Q-values in
[0, f k_q]; the paper's f = 1/2), ``blend_scale`` and ``reflex_refinement`` (their checks, saving and the
schedule; their formulas are in test_kernels.py and test_learners.py), and the warning when a map stays tiny.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from table1 import learner_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.common.validation import resolve_observation_scale
from sb3_cq.learners.td import TDLearner
from sb3_cq.reflexes.gym_tasks import MountainCarReflex

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]


def _learner(**kwargs) -> TDLearner:
    return TDLearner(2, STEER, reflex_index=lambda x: 2, seed=0, **learner_kwargs(**kwargs))


def test_observation_scale_places_units_at_x_over_s_and_measures_k_r_there():
    learner = _learner(receptive_field=0.2, observation_scale=[10.0, 0.1])
    learner.start(np.array([5.0, 0.05]))
    assert learner.itpm.positions[0].tolist() == pytest.approx([0.5, 0.5])
    # raw distance 1.5 along dimension 0 is 0.15 in scaled units: inside k_r = 0.2, no new unit
    learner.step(0.0, np.array([6.5, 0.05]))
    assert learner.itpm.n_units == 1
    # raw 0.025 along dimension 1 is 0.25 in scaled units: outside k_r, a new unit at x / s
    learner.step(0.0, np.array([6.5, 0.075]))
    assert learner.itpm.n_units == 2
    assert learner.itpm.positions[1].tolist() == pytest.approx([0.65, 0.75])


def test_the_reflex_sees_the_raw_observation():
    seen = []
    learner = TDLearner(
        2,
        STEER,
        reflex_index=lambda x: seen.append(np.array(x)) or 2,
        observation_scale=[4.0, 4.0],
        **learner_kwargs(),
    )
    learner.start(np.array([2.0, 1.0]))
    assert seen[0].tolist() == [2.0, 1.0]


def test_no_scale_is_bit_identical_to_a_scale_of_one():
    rng = np.random.default_rng(1)
    xs = rng.uniform(0, 1, size=(300, 2))
    out = []
    for scale in (None, [1.0, 1.0]):
        learner = _learner(receptive_field=0.1, observation_scale=scale)
        learner.start(xs[0])
        deltas = [learner.step(float(k % 3) - 1.0, x) for k, x in enumerate(xs[1:])]
        out.append((deltas, learner.itpm.q_values.copy(), learner.itpm.positions.copy()))
    assert out[0][0] == out[1][0]
    assert np.array_equal(out[0][1], out[1][1]) and np.array_equal(out[0][2], out[1][2])


def test_resolve_observation_scale():
    box = spaces.Box(np.array([-1.2, -0.07]), np.array([0.6, 0.07]))
    assert resolve_observation_scale("bounds", box) == pytest.approx([1.8, 0.14])
    assert resolve_observation_scale(2.0, box) == [2.0, 2.0]
    assert resolve_observation_scale(None, box) is None
    with pytest.raises(ValueError, match="finite bounds"):
        resolve_observation_scale("bounds", spaces.Box(-np.inf, np.inf, (2,)))
    with pytest.raises(ValueError, match="has 3 values but the observation space has 2"):
        resolve_observation_scale([1, 2, 3], box)


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.3])
def test_other_q_fraction_bounds_the_other_q_values(fraction):
    learner = _learner(initial_q=3.0, other_q_fraction=fraction)
    for k in range(50):  # section 2.1: units created from the reflex (its action: index 2)
        learner._new_unit(np.array([float(k), 0.0]), np.array([float(k), 0.0]))
    q = learner.itpm.q_values
    others = np.delete(q, 2, axis=1)
    assert np.all(q[:, 2] == 3.0)  # Q(u, a') = k_q
    assert others.min() >= 0.0 and others.max() <= 3.0 * fraction
    if fraction:
        assert others.max() > 0.8 * 3.0 * fraction  # uniform over the whole [0, f k_q]
    else:
        assert not others.any()


def test_other_q_fraction_one_half_is_the_paper_bit_for_bit():
    rng = np.random.default_rng(2)
    xs = rng.uniform(0, 1, size=(200, 2))
    qs = []
    for kwargs in ({}, {"other_q_fraction": 0.5}):
        learner = _learner(receptive_field=0.05, **kwargs)
        learner.start(xs[0])
        for x in xs[1:]:
            learner.step(0.1, x)
        qs.append(learner.itpm.q_values.copy())
    assert np.array_equal(qs[0], qs[1])


def test_options_round_trip_through_a_model_file(tmp_path):
    env = gym.make("MountainCarContinuous-v0")
    model = ContinuousActionQ(
        "ITPMPolicy", env, reflex=MountainCarReflex(), observation_scale="bounds", other_q_fraction=0.2,
        receptive_field=0.1, seed=0,
    )  # fmt: skip
    model.learn(300)
    model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip", env=env)
    assert loaded.observation_scale == "bounds" and loaded.other_q_fraction == 0.2
    assert loaded.policy.learner.observation_scale == pytest.approx([1.8, 0.14])
    obs = np.array([[-0.5, 0.01], [0.3, -0.02]], dtype=np.float32)
    assert np.array_equal(model.predict(obs)[0], loaded.predict(obs)[0])


def test_a_map_that_stays_tiny_warns_once():
    env = gym.make("MountainCarContinuous-v0")
    model = ContinuousActionQ("ITPMPolicy", env, reflex=MountainCarReflex(), receptive_field=0.5, seed=0)
    with pytest.warns(UserWarning, match=r"only \d units after 1000 steps.*observation_scale='bounds'"):
        model.learn(1000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.learn(100, reset_num_timesteps=False)  # once only


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"blend_scale": -0.1}, r"blend_scale \(κ\) is -0.1: expected a number in \[0, 1\]"),
        ({"blend_scale": 1.5}, r"blend_scale \(κ\) is 1.5"),
        ({"blend_scale": float("nan")}, r"blend_scale \(κ\) is nan"),
        ({"blend_scale": lambda progress: 2.0}, "schedule's value at progress_remaining 1.0 is 2.0"),
        ({"reflex_refinement": 1.0}, r"reflex_refinement \(τ\) must be in \[0, 1\)"),
        ({"reflex_refinement": -0.5}, r"reflex_refinement \(τ\) must be in \[0, 1\)"),
    ],
)
def test_the_new_options_refuse_bad_values(kwargs, words):
    with pytest.raises(ValueError, match=words):
        ContinuousActionQ("ITPMPolicy", "MountainCarContinuous-v0", **kwargs)


def test_the_new_options_are_saved_and_a_schedule_drives_the_blend(tmp_path):
    from stable_baselines3.common.utils import LinearSchedule

    env = gym.make("MountainCarContinuous-v0")
    model = ContinuousActionQ(
        "ITPMPolicy", env, seed=0, blend_scale=LinearSchedule(1.0, 0.0, 1.0), reflex_refinement=0.5,
        observation_scale="bounds",
    )  # fmt: skip
    assert model.policy.learner.blend_scale == 1.0  # at progress 1
    model.learn(400)
    assert model.policy.learner.blend_scale == 0.0  # κ where learning stopped (progress 0), as saved
    model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip")
    assert loaded.reflex_refinement == 0.5 and loaded.policy.learner.reflex_refinement == 0.5
    assert loaded.blend_scale(0.25) == pytest.approx(0.25)
    obs = np.array([[-0.5, 0.01]], dtype=np.float32)
    np.testing.assert_array_equal(loaded.predict(obs)[0], model.predict(obs)[0])
