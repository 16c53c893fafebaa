"""The rules of choice and confirmation of ``benchmarks.scripts.learner_options`` (``learner_tables``), on
made-up runs: round 9's two-room rule, and round 31's limit on the failures while learning, read from the
entry before round 26 rather than from the tuned entry."""

from __future__ import annotations

import pytest

from benchmarks.scripts.learner_rounds import BASELINE, BEFORE_26, FAILURE_REFERENCE
from benchmarks.scripts.learner_tables import choose, confirmed


def _runs(name: str, rewards: list[float], failures: float, collisions: float = 0.0) -> list[dict]:
    return [
        {
            "setting": name,
            "seed": k,
            "eval": {"reward": reward, "collisions": 0.0},
            "learn_failures_total": failures,
            "learn_collisions": collisions if k == 0 else 0.0,
        }
        for k, reward in enumerate(rewards)
    ]


# the tuned entry fails 40 times while learning, the entry before round 26 130; "explores" scores best and
# fails 100 times (under the reference, over the tuned entry); "collides" scores higher still but collides
ROOM = [
    *_runs(BASELINE, [14.0, 15.0, 16.0], 40.0),
    *_runs(BEFORE_26, [5.0, 6.0, 7.0], 130.0),
    *_runs("explores", [17.0, 18.0, 19.0], 100.0),
    *_runs("collides", [30.0, 30.0, 30.0], 10.0, collisions=1.0),
]
NAMES = [BASELINE, BEFORE_26, "explores", "collides"]


def test_round_9s_rule_limits_the_failures_by_the_tuned_entrys():
    assert choose(ROOM, NAMES, ROOM) == BASELINE  # "explores" fails more than 40, "collides" collides


def test_round_31s_rule_limits_them_by_the_entry_before_round_26_and_never_chooses_it():
    assert FAILURE_REFERENCE[31] == BEFORE_26
    assert choose(ROOM, NAMES, ROOM, BEFORE_26) == "explores"
    # the reference's own row is no candidate, even where it would be the best admissible one
    lower = [
        {**r, "eval": {"reward": 50.0, "collisions": 0.0}} if r["setting"] == BEFORE_26 else r for r in ROOM
    ]
    assert choose(lower, NAMES, lower, BEFORE_26) == "explores"
    # the other room's conditions hold too: there "explores" fails more than the reference
    other = [{**r, "learn_failures_total": 200.0} if r["setting"] == "explores" else r for r in ROOM]
    assert choose(ROOM, NAMES, other, BEFORE_26) == BASELINE


@pytest.mark.parametrize(
    ("reference", "failures_ok", "said"),
    [
        (BASELINE, False, "failures while learning not higher: no"),
        (BEFORE_26, True, f"failures while learning not higher than {BEFORE_26}'s: yes"),
    ],
)
def test_the_confirmation_reads_the_failures_against_the_rounds_reference(reference, failures_ok, said):
    # 17-19 against 14-16: Welch's t = 3 / sqrt(2/3) = 3.67 on 4 degrees of freedom, p 0.021 < 0.05
    sentence = confirmed(ROOM, "explores", reference)
    assert "evaluation reward higher at Welch's p < 0.05: yes (p 0.0213)" in sentence and said in sentence
    assert sentence.endswith("**explores: confirmed.**" if failures_ok else "**explores: not confirmed.**")


def _steering_runs(name: str, steer: list[float], rewards: list[float], failures: float = 40.0) -> list[dict]:
    runs = _runs(name, rewards, failures)
    for run, value in zip(runs, steer, strict=True):
        run["eval"]["steer"] = value
    return runs


@pytest.mark.parametrize(
    ("rewards", "failures", "verdict", "said"),
    [
        (
            [15.0, 15.0, 15.0],
            40.0,
            "confirmed",
            "mean evaluation reward not lower: yes",
        ),  # 15 = 15: not lower
        ([13.0, 14.0, 15.0], 40.0, "not confirmed", "mean evaluation reward not lower: no"),  # 14 < 15
        ([15.0, 15.0, 15.0], 41.0, "not confirmed", "failures while learning not higher: no"),
    ],
)
def test_round_33s_confirmation_asks_for_less_steering_at_no_lower_reward(rewards, failures, verdict, said):
    from benchmarks.scripts.learner_tables import STEERING_CONFIRMATIONS, confirmed_straighter

    # steering 1,500-1,700 against 1,900-2,100: Welch's t = 400 / sqrt(2 × 10,000 / 3) = 4.90, 4 dof, p 0.008
    runs = _steering_runs(BASELINE, [1900.0, 2000.0, 2100.0], [14.0, 15.0, 16.0])
    runs += _steering_runs("straighter", [1500.0, 1600.0, 1700.0], rewards, failures)
    sentence = confirmed_straighter(runs, "straighter")
    assert 33 in STEERING_CONFIRMATIONS
    assert "evaluation steering lower at Welch's p < 0.05: yes (p 0.00805)" in sentence and said in sentence
    assert sentence.endswith(f"**straighter: {verdict}.**")


def test_round_34_caps_the_failures_while_learning_at_the_entry_before_round_26():
    from benchmarks.scripts.learner_tables import STEERING_CONFIRMATIONS, confirmed_straighter

    # 41 failures while learning: above the tuned entry's 40, below the reference's 130
    runs = _steering_runs(BASELINE, [1900.0, 2000.0, 2100.0], [14.0, 15.0, 16.0])
    runs += _steering_runs(BEFORE_26, [2500.0, 2600.0, 2700.0], [5.0, 6.0, 7.0], failures=130.0)
    runs += _steering_runs("straighter", [1500.0, 1600.0, 1700.0], [15.0, 15.0, 15.0], failures=41.0)
    assert 34 in STEERING_CONFIRMATIONS and FAILURE_REFERENCE[34] == BEFORE_26
    assert confirmed_straighter(runs, "straighter").endswith("**straighter: not confirmed.**")
    sentence = confirmed_straighter(runs, "straighter", BEFORE_26)
    assert f"failures while learning not higher than {BEFORE_26}'s: yes" in sentence
    assert sentence.endswith("**straighter: confirmed.**")
