"""The units made at failure states, two options beyond the paper: ``insert_at_failures=False`` (step 4
inserts a unit at a failure state only outside every receptive field; True, the default, is the paper's unit
at every failure state), ``failure_field`` ϕ < 1 (such a unit's field is ϕ k_r) and ``predict_failure_field``
ϕ_p (that field in predict alone). Checked by hand in every variant, through the learner's state and a model
file, and bad values refused by name."""

from __future__ import annotations

import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from table1 import learner_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.td import TDLearner

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]
VARIANTS = [(a, r) for a in ("continuous", "discrete") for r in ("discounted", "average")]


def _learner(action_mode: str, reward_mode: str, **kwargs) -> TDLearner:
    kwargs = {"other_q_fraction": 0.0, "receptive_field": 0.5, "initial_q": 3.0, **kwargs}
    return TDLearner(
        2, STEER, action_mode, reward_mode, reflex_index=lambda x: 2, seed=0, **learner_kwargs(**kwargs)
    )


@pytest.mark.parametrize(("action_mode", "reward_mode"), VARIANTS)
def test_a_failure_inside_a_field_inserts_a_unit_only_in_the_papers_form(action_mode, reward_mode):
    # unit 0 at (0.2, 0.2); a failure at (0.3, 0.2), inside its field (0.1 < k_r = 0.5), then a step outside
    # every field (1.5, 1.5): the paper's step 4 inserts units 1 and 2, the option only unit 1 (at (1.5, 1.5))
    counts = {}
    for insert in (True, False):
        learner = _learner(action_mode, reward_mode, insert_at_failures=insert)
        learner.start(np.array([0.2, 0.2]))
        learner.step(-3.0, np.array([0.3, 0.2]), failure=True)
        after_failure = learner.itpm.n_units
        learner.step(0.1, np.array([1.5, 1.5]))
        counts[insert] = (after_failure, learner.itpm.n_units, learner.unit)
    assert counts[True] == (2, 3, 2)
    assert counts[False] == (1, 2, 1)


def test_without_a_unit_the_failure_is_classified_by_the_nearest_unit_by_hand():
    # discrete, discounted: k_q = 3, the others 0, α = 0.1, γ = 0.95. The failure x' = (0.3, 0.2) lies in unit
    # 0's field: a' = 2 there (Q(0, 2) = 3), δ = −3 + 0.95 · 3 − 3 = −3.15 and Q(0, 2) = 3 − 0.315 (e = 1).
    # The paper's form inserts u at x' instead: δ = −3 + 0.95 · k_q − 3, the same number, on another unit.
    learner = _learner("discrete", "discounted", insert_at_failures=False, learning_rate=0.1, gamma=0.95)
    learner.start(np.array([0.2, 0.2]))
    delta = learner.step(-3.0, np.array([0.3, 0.2]), failure=True)
    assert delta == pytest.approx(-3.15)
    assert learner.pair == (0, 2, 0.0, 0.0) and learner.itpm.n_units == 1
    assert learner.itpm.q_values[0, 2] == pytest.approx(3.0 - 0.315)


def test_the_default_is_the_papers_and_the_option_is_saved(tmp_path):
    assert ContinuousActionQ("ITPMPolicy", "WallFollowing-v1").policy.learner.insert_at_failures is True
    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0, insert_at_failures=False).learn(500)
    model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip")
    assert loaded.insert_at_failures is False and loaded.policy.learner.insert_at_failures is False
    np.testing.assert_array_equal(loaded.policy.itpm.positions, model.policy.itpm.positions)


@pytest.mark.parametrize("value", [0, 1, "no", None, 0.5])
def test_a_non_bool_is_refused_by_name(value):
    with pytest.raises(TypeError, match=r"insert_at_failures must be True .* or False"):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", insert_at_failures=value)


@pytest.mark.parametrize(("action_mode", "reward_mode"), VARIANTS)
def test_a_unit_made_at_a_failure_has_the_field_phi_k_r(action_mode, reward_mode):
    # k_r = 0.5, ϕ = 0.4: unit 0 at (0.2, 0.2) from start (field 0.5); a failure at (1.5, 1.5) makes unit 1
    # (field 0.2); x' = (1.5, 1.8) lies 0.3 from unit 1, nearest, outside its field: unit 2 (field 0.5).
    # With ϕ = 1 (the paper) x' lies inside unit 1's field and no unit is made.
    for phi, units in ((0.4, 3), (1.0, 2)):
        learner = _learner(action_mode, reward_mode, failure_field=phi)
        learner.start(np.array([0.2, 0.2]))
        learner.step(-3.0, np.array([1.5, 1.5]), failure=True)
        learner.step(0.1, np.array([1.5, 1.8]))
        assert learner.itpm.n_units == units
    assert learner.made_at_failure == []  # kept only while ϕ < 1
    learner = _learner(action_mode, reward_mode, failure_field=0.4)
    learner.start(np.array([0.2, 0.2]))
    learner.step(-3.0, np.array([1.5, 1.5]), failure=True)
    learner.step(0.1, np.array([1.5, 1.8]))
    assert learner.made_at_failure == [False, True, False]
    # predict's inside test reads the same radii: (1.5, 1.35) is 0.15 from unit 1 (inside ϕ k_r = 0.2),
    # (1.5, 1.25) is 0.25 from it, its nearest (unit 2 lies 0.55 away): outside
    _, _, inside = learner.greedy_actions(np.array([[1.5, 1.35], [1.5, 1.25]]))
    assert inside.tolist() == [True, False]


def test_the_failure_flags_are_saved_with_the_state_and_checked():
    learner = _learner("continuous", "discounted", failure_field=0.4)
    learner.start(np.array([0.2, 0.2]))
    learner.step(-3.0, np.array([1.5, 1.5]), failure=True)
    state = learner.get_state()
    assert state["made_at_failure"].tolist() == [False, True]
    other = _learner("continuous", "discounted", failure_field=0.4)
    other.set_state(state)
    assert other.made_at_failure == [False, True]
    for bad in (np.array([True]), np.array([0, 1]), "yes"):
        with pytest.raises(Exception, match="entry 'made_at_failure'"):
            other.check_state({**state, "made_at_failure": bad})


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"failure_field": 0.0}, ValueError, r"failure_field \(ϕ\) must be in \(0, 1\]"),
        ({"failure_field": 1.5}, ValueError, r"failure_field \(ϕ\) must be in \(0, 1\]"),
        ({"failure_field": float("nan")}, ValueError, "failure_field must be finite"),
        ({"failure_field": 0.5, "neighbor_smoothing": 0.5}, ValueError, "cannot be combined with"),
        ({"failure_field": 0.5, "replay_size": 9, "replay_updates": 1}, ValueError, "cannot be combined"),
        ({"predict_failure_field": 0.0}, ValueError, r"predict_failure_field \(ϕ_p\) must be in \(0, 1\]"),
        ({"predict_failure_field": 2.0}, ValueError, r"predict_failure_field \(ϕ_p\) must be in \(0, 1\]"),
        ({"predict_failure_field": "half"}, TypeError, "predict_failure_field must be a real number"),
        ({"predict_failure_field": 0.5, "neighbor_smoothing": 0.5}, ValueError, "cannot be combined with"),
    ],
)
def test_bad_failure_fields_are_refused(kwargs, error, words):
    with pytest.raises(error, match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", **kwargs)


@pytest.mark.parametrize(("action_mode", "reward_mode"), VARIANTS)
def test_predict_failure_field_shrinks_the_failure_units_in_predict_alone(action_mode, reward_mode):
    # the map of test_a_unit_made_at_a_failure_has_the_field_phi_k_r, learnt with ϕ = 1 (the paper) and
    # ϕ_p = 0.4: learning inserts exactly the paper's units (x' = (1.5, 1.8) lies in unit 1's field k_r, no
    # unit 2), every state entry equal to the paper's learner's but the flags; predict reads ϕ_p k_r = 0.2
    # for unit 1: (1.5, 1.35), 0.15 from it, is inside, (1.5, 1.8), 0.3 from it, outside (the reflex acts)
    runs = {}
    for phi_p in (None, 0.4):
        learner = _learner(action_mode, reward_mode, predict_failure_field=phi_p)
        learner.start(np.array([0.2, 0.2]))
        learner.step(-3.0, np.array([1.5, 1.5]), failure=True)
        learner.step(0.1, np.array([1.5, 1.8]))
        runs[phi_p] = learner
    paper, option = runs[None], runs[0.4]
    assert option.itpm.n_units == paper.itpm.n_units == 2 and option.made_at_failure == [False, True]
    assert paper.made_at_failure == [] and "made_at_failure" not in paper.get_state()
    paper_state, option_state = paper.get_state(), option.get_state()
    assert set(option_state) - set(paper_state) == {"made_at_failure"}
    for key, value in paper_state.items():
        np.testing.assert_array_equal(np.asarray(option_state[key]), np.asarray(value))
    probe = np.array([[1.5, 1.35], [1.5, 1.8], [0.3, 0.2]])
    assert paper.greedy_actions(probe)[2].tolist() == [True, True, True]
    assert option.greedy_actions(probe)[2].tolist() == [True, False, True]


def test_predict_failure_field_is_saved_and_a_model_deploys_with_it(tmp_path):
    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0, predict_failure_field=0.5).learn(600)
    paper = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0).learn(600)
    np.testing.assert_array_equal(model.policy.itpm.q_values, paper.policy.itpm.q_values)  # learning: ϕ = 1
    model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip")
    assert loaded.predict_failure_field == 0.5 and loaded.policy.learner.predict_failure_field == 0.5
    assert loaded.policy.learner.made_at_failure == model.policy.learner.made_at_failure
    assert any(model.policy.learner.made_at_failure)  # the robot failed in 600 steps: some flags are set
    obs = np.asarray(model.policy.itpm.positions, dtype=np.float32) + 0.05
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )
    assert ContinuousActionQ("ITPMPolicy", "WallFollowing-v1").predict_failure_field is None
