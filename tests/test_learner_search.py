"""Round 22's search (benchmarks/scripts/learner_search.py): its space, objective and choice, by hand."""

from __future__ import annotations

import optuna
import pytest

from benchmarks.scripts import learner_search

ROOM, FURNISHED = learner_search.ROOMS
TUNED = {
    ROOM: {"reward": 5.0, "learn_failures": 130.0, "collisions": 0.0},
    FURNISHED: {"reward": -10.0, "learn_failures": 680.0, "collisions": 0.0},
}


def _means(room_reward, furnished_reward, room_failures=100.0, furnished_failures=600.0, collisions=0.0):
    return {
        ROOM: {"reward": room_reward, "learn_failures": room_failures, "collisions": collisions},
        FURNISHED: {"reward": furnished_reward, "learn_failures": furnished_failures, "collisions": 0.0},
    }


@pytest.mark.parametrize(
    ("means", "value", "fits"),
    [
        (_means(9.0, -8.0), 2.0, True),  # gains 4 and 2: the smaller is 2
        (_means(15.0, -12.0), -2.0, True),  # a room gain cannot hide a furnished-room loss
        (_means(9.0, -8.0, furnished_failures=681.0), 2.0, False),  # more failures while learning there
        (_means(9.0, -8.0, room_failures=130.0), 2.0, True),  # as many as the tuned entry: admitted
        (_means(9.0, -8.0, collisions=1.0), 2.0, False),  # a collision
    ],
)
def test_the_objective_and_the_conditions_by_hand(means, value, fits):
    assert learner_search.objective(means, TUNED) == pytest.approx(value)
    assert learner_search.admissible(means, TUNED) is fits


def test_the_choice_is_the_best_admissible_trial_above_zero():
    trials = [
        {"number": 0, "objective": 5.0, "admissible": False},
        {"number": 1, "objective": 2.0, "admissible": True},
        {"number": 2, "objective": 3.0, "admissible": True},
    ]
    assert learner_search.choose(trials) == 2
    assert learner_search.choose([{**t, "objective": -t["objective"]} for t in trials]) is None
    assert learner_search.choose([]) is None


def test_a_trial_draws_the_protocols_space():
    # the zoo sampler's eight hyperparameters (as ContinuousActionQ arguments) and the three options, R on
    trial = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=0)).ask()
    changes = learner_search.settings(trial)
    assert set(changes) == {
        "receptive_field", "initial_q", "nearest_lr", "neighbor_lr", "trace_decay", "gamma", "learning_rate",
        "other_q_fraction", "reflex_as_action", "reflex_action_lead", "neighbor_smoothing",
        "reflex_yields_at_failures",
    }  # fmt: skip
    assert changes["reflex_as_action"] is True and 0.05 <= changes["reflex_action_lead"] <= 3.0
    assert changes["neighbor_smoothing"] in (0.0, 0.25, 0.5)
    assert changes["neighbor_lr"] <= changes["nearest_lr"]


def test_round_27_draws_the_blend_scale_too_and_starts_from_the_shipped_entry():
    trial = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=0)).ask()
    changes = learner_search.settings(trial, blend_scale=True)
    assert 0.0 <= changes["blend_scale"] <= 1.0
    search = learner_search.SEARCHES[27]
    assert search.seeds == range(1000, 1010) and search.blend_scale and search.start["blend_scale"] == 1.0
    from benchmarks.runner.zoo import search_trial
    from sb3_cq.zoo import convert_caq_params

    start = convert_caq_params({k: v for k, v in search.start.items() if k != "average_reward_lr"})
    # round 27's first trial is the entry shipped when it ran (search #70, from round 26 to round 34)
    shipped = search_trial(22, 70)
    assert shipped["reflex_as_action"] is True and set(shipped) - set(start) == {"reflex_as_action"}  # fixed
    for key, value in shipped.items():
        if key != "reflex_as_action":
            assert start[key] == pytest.approx(value, rel=1e-12), key
