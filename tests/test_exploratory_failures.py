"""``insert_at_exploratory_failures`` (beyond the paper; sb3_cq/learners/td.py, learner_options round 31):
False keeps step 4's unit at a failure state for the failures reached by a greedy action; a failure reached
by a non-greedy one (ε_f here) inserts a unit only outside every receptive field, as any state does. Checked
by hand on the map's size and the TD update, over a run against the default, saved with the model, and
refused where it does not apply."""

from __future__ import annotations

import numpy as np
import pytest
import wallfollow  # noqa: F401  (registers the env ids)
from model_files import resumed_with_two_envs
from table1 import learner_kwargs

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.td import TDLearner

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]


def _learner(epsilon: float, inserts: bool, receptive_field: float = 5.0) -> TDLearner:
    # k_q = 3, f = 0: a new unit is Q = [0, 0, 0, 0, 0, 3], R leading (the reflex: action 2); k_r = 5 puts
    # every situation below inside unit 0's field
    kwargs = {"other_q_fraction": 0.0, "initial_q": 3.0, "receptive_field": receptive_field}
    return TDLearner(
        2, STEER, "continuous", reflex_index=lambda x: 2, seed=0, reflex_as_action=True,
        fixed_action_exploration=epsilon, insert_at_exploratory_failures=inserts, **learner_kwargs(**kwargs),
    )  # fmt: skip


@pytest.mark.parametrize("inserts", [True, False])
def test_a_failure_after_an_explored_action_inserts_a_unit_only_by_default(inserts):
    # ε_f = 1: every selection after start explores, so the step into the failure state follows a
    # non-greedy action (robot.greedy False); the failure state lies inside unit 0's field
    learner = _learner(1.0, inserts)
    learner.start(np.array([0.2, 0.2]))
    learner.step(0.1, np.array([0.25, 0.2]))
    assert not learner.robot.greedy and learner.itpm.n_units == 1
    explored = learner.robot.pair.best
    before = float(learner.itpm.q_values[0, explored])
    delta = learner.step(-1.0, np.array([0.3, 0.2]), failure=True)
    assert learner.itpm.n_units == (2 if inserts else 1)
    # TD learns from it either way: δ = z + γ Q(i', a') − Q(i, a), ΔQ(0, l) = α δ (its trace is 1)
    assert delta != 0.0
    assert learner.itpm.q_values[0, explored] == pytest.approx(before + learner.learning_rate * delta)


@pytest.mark.parametrize("inserts", [True, False])
def test_a_failure_after_a_greedy_action_inserts_a_unit_in_both(inserts):
    learner = _learner(0.0, inserts)  # no exploration: every action is greedy
    learner.start(np.array([0.2, 0.2]))
    learner.step(0.1, np.array([0.25, 0.2]))
    assert learner.robot.greedy
    learner.step(-1.0, np.array([0.3, 0.2]), failure=True)
    assert learner.itpm.n_units == 2


def test_an_explored_failure_outside_every_field_still_inserts_a_unit():
    learner = _learner(1.0, False, receptive_field=0.01)
    learner.start(np.array([0.2, 0.2]))
    learner.step(0.1, np.array([0.2, 0.205]))  # inside (0.005 < 0.01): explores
    assert not learner.robot.greedy and learner.itpm.n_units == 1
    learner.step(-1.0, np.array([0.5, 0.5]), failure=True)  # far outside: step 4 inserts a unit
    assert learner.itpm.n_units == 2


def test_over_a_run_it_makes_fewer_units_and_the_default_is_unchanged():
    def run(**kwargs) -> ContinuousActionQ:
        options = {"reflex_as_action": True, "fixed_action_exploration": 0.2, **kwargs}
        return ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=3, **options).learn(1500)

    default, explicit, off = (
        run(),
        run(insert_at_exploratory_failures=True),
        run(insert_at_exploratory_failures=False),
    )
    np.testing.assert_array_equal(default.policy.itpm.q_values, explicit.policy.itpm.q_values)
    assert off.policy.itpm.n_units < default.policy.itpm.n_units


def test_a_model_with_it_saves_loads_and_resumes_exactly_with_two_envs(tmp_path):
    _, _, resumed = resumed_with_two_envs(
        tmp_path, reflex_as_action=True, fixed_action_exploration=0.2, insert_at_exploratory_failures=False
    )
    assert resumed.insert_at_exploratory_failures is False
    assert resumed.policy.learner.insert_at_exploratory_failures is False


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        (
            {"insert_at_exploratory_failures": 0},
            r"insert_at_exploratory_failures must be True or False, got 0",
        ),
        ({"insert_at_exploratory_failures": "no"}, r"must be True or False, got 'no'"),
        (
            {"insert_at_exploratory_failures": False, "insert_at_failures": False},
            r"with insert_at_failures=False no failure inserts one inside a field already",
        ),
    ],
)
def test_bad_values_and_combinations_are_refused(kwargs, words):
    with pytest.raises((TypeError, ValueError), match=words):
        ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", **kwargs)
