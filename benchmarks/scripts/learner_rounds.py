"""The settings of each round of ``benchmarks.scripts.learner_options`` (issue 20): what each round runs.

Each entry names a setting and the ContinuousActionQ arguments it changes from the shipped ``-conf tuned``
entry of WallFollowing-v1; ``"linear"`` (or ``("linear", start)``) stands for SB3's ``LinearSchedule`` from
1 (or ``start``) to 0 over learning. Each round's protocol (why these settings, the seeds, the rule of
choice) is the docstring of ``benchmarks.scripts.learner_options``, committed before the round ran; the
tables were moved here unchanged from that script when round 14 was added (it had reached 600 lines).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from benchmarks.paths import ROOT

#: the shipped ``-conf tuned`` entry at the commit a round ran: tune_caq's trial caq-furnished-v1-f#57 for
#: rounds 1-26, search #70 for rounds 27-34, search #70 with κ = 0 once round 34 shipped it (rerunning an
#: older round's command now starts from it). The label keeps round 1's "κ=1", which every report and
#: learner_summary read the tuned row by, although since round 34 that entry has κ = 0
BASELINE = "tuned (κ=1)"

#: name -> the ContinuousActionQ arguments changed from the tuned entry
SETTINGS: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "κ=0.5": {"blend_scale": 0.5},
    "κ=0.25": {"blend_scale": 0.25},
    "κ=0": {"blend_scale": 0.0},
    "κ 1→0": {"blend_scale": "linear"},
}


#: round 2: name -> the ContinuousActionQ arguments changed from the tuned entry
SETTINGS_2: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "τ=0.25": {"reflex_refinement": 0.25},
    "τ=0.5": {"reflex_refinement": 0.5},
    "τ=0.75": {"reflex_refinement": 0.75},
}

#: round 3: name -> the ContinuousActionQ arguments changed from the tuned entry
SETTINGS_3: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "c=0.5": {"exploration_bonus": 0.5},
    "c=1.5": {"exploration_bonus": 1.5},
    "c=4.5": {"exploration_bonus": 4.5},
    "c 4.5→0": {"exploration_bonus": ("linear", 4.5)},
}

#: round 4: name -> the ContinuousActionQ arguments changed from the tuned entry (cheapest first)
SETTINGS_4: dict[str, dict[str, Any]] = {BASELINE: {}}
for _n in (1, 4, 16):
    for _k in (1000, 10000):
        SETTINGS_4[f"replay K={_k} n={_n}"] = {"replay_size": _k, "replay_updates": _n}

#: round 5: name -> the ContinuousActionQ arguments changed from the tuned entry (ς in increasing order: a tie
#: keeps the one nearer the paper)
SETTINGS_5: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "ς=0.25": {"neighbor_smoothing": 0.25},
    "ς=0.5": {"neighbor_smoothing": 0.5},
    "ς=1": {"neighbor_smoothing": 1.0},
}
#: round 6: name -> the ContinuousActionQ arguments changed from the tuned entry (ω in increasing order: a tie
#: keeps the one nearer the paper)
SETTINGS_6: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "ω=0.5": {"reflex_advice": 0.5},
    "ω=1.5": {"reflex_advice": 1.5},
    "ω=4.5": {"reflex_advice": 4.5},
}
#: round 7: round 5's choice combined with round 1's κ and round 2's τ (nearest the paper first)
SETTINGS_7: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "ς=0.5 alone": {"neighbor_smoothing": 0.5},
    "ς=0.5 κ=0.5": {"neighbor_smoothing": 0.5, "blend_scale": 0.5},
    "ς=0.5 κ=0": {"neighbor_smoothing": 0.5, "blend_scale": 0.0},
    "ς=0.5 τ=0.75": {"neighbor_smoothing": 0.5, "reflex_refinement": 0.75},
}
#: round 8: round 5's choice on 30 fresh held-out seeds (``ROUND_CONFIRM_SEEDS``)
SETTINGS_8: dict[str, dict[str, Any]] = {BASELINE: {}, "ς=0.5": {"neighbor_smoothing": 0.5}}
#: round 9: no unit at failure states inside a receptive field, alone and with ς = 0.5
SETTINGS_9: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "no unit at failures": {"insert_at_failures": False},
    "no unit at failures, ς=0.5": {"insert_at_failures": False, "neighbor_smoothing": 0.5},
}
#: round 10: smaller receptive fields for the units made at failure states
SETTINGS_10: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "ϕ=0.75": {"failure_field": 0.75},
    "ϕ=0.5": {"failure_field": 0.5},
    "ϕ=0.25": {"failure_field": 0.25},
}
#: round 13: round 10's smaller fields in predict alone (learning unchanged)
SETTINGS_13: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "ϕ_p=0.75": {"predict_failure_field": 0.75},
    "ϕ_p=0.5": {"predict_failure_field": 0.5},
    "ϕ_p=0.25": {"predict_failure_field": 0.25},
}
#: round 14: the reflex itself as an (M+1)-th action of every unit, alone and without the blend (κ = 0)
SETTINGS_14: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "reflex as action": {"reflex_as_action": True},
    "reflex as action, κ=0": {"reflex_as_action": True, "blend_scale": 0.0},
}
#: round 15: R with a lead μ over the paper's own row (the smallest lead first)
SETTINGS_15: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "R lead μ=0.3": {"reflex_as_action": True, "reflex_action_lead": 0.3},
    "R lead μ=1": {"reflex_as_action": True, "reflex_action_lead": 1.0},
    "R lead μ=3": {"reflex_as_action": True, "reflex_action_lead": 3.0},
}
#: round 17: round 8's ς = 0.5 with round 15's R lead μ = 0.3
SETTINGS_17: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "ς=0.5, R lead μ=0.3": {"neighbor_smoothing": 0.5, "reflex_as_action": True, "reflex_action_lead": 0.3},
}
#: round 18: round 17's combination measured on fresh held-out seeds (no choice)
SETTINGS_18: dict[str, dict[str, Any]] = dict(SETTINGS_17)
#: round 19: R without its lead in the units made at failure states (round 15's μ), alone and with ς = 0.5
_NO_LEAD_AT_FAILURES = {"reflex_as_action": True, "reflex_action_lead": 0.3, "reflex_lead_at_failures": False}
SETTINGS_19: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "R lead μ=0.3, none at failures": dict(_NO_LEAD_AT_FAILURES),
    "ς=0.5, R lead μ=0.3, none at failures": {"neighbor_smoothing": 0.5, **_NO_LEAD_AT_FAILURES},
}
#: round 20: a failure closes R's lead in proportion to each unit's trace on R (round 15's μ; ς; μ = 1)
_YIELDS = {"reflex_as_action": True, "reflex_yields_at_failures": True}
SETTINGS_20: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "R lead μ=0.3, yields": {**_YIELDS, "reflex_action_lead": 0.3},
    "ς=0.5, R lead μ=0.3, yields": {"neighbor_smoothing": 0.5, **_YIELDS, "reflex_action_lead": 0.3},
    "ς=0.5, R lead μ=1, yields": {"neighbor_smoothing": 0.5, **_YIELDS, "reflex_action_lead": 1.0},
}
#: round 21: the tuned entry and round 20's choice against the reflex (a measurement, no choice)
_CHOICE_20 = "R lead μ=0.3, yields"
SETTINGS_21: dict[str, dict[str, Any]] = {BASELINE: {}, _CHOICE_20: SETTINGS_20[_CHOICE_20]}
#: round 22: the trial chosen by ``benchmarks.scripts.learner_search`` (its file, once that search has run)
SEARCH_22 = ROOT / "benchmarks" / "results" / "learner" / "search-22.json"


def search_file(number: int) -> Path:
    """The file of round ``number``'s search (``benchmarks.scripts.learner_search``)."""
    return SEARCH_22.with_name(f"search-{number}.json")


def _search_choice(number: int = 22) -> dict[str, dict[str, Any]]:
    # a search's choice by its rule, named "search #N" (round 22) or "search 27 #N" (round 27)
    path = search_file(number)
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    chosen = [t for t in data["trials"] if t["number"] == data["choice"]]
    label = "search" if number == 22 else f"search {number}"
    return {f"{label} #{t['number']}": t["changes"] for t in chosen}


def _search_trial(number: int) -> dict[str, dict[str, Any]]:
    if not SEARCH_22.exists():
        return {}
    trials = json.loads(SEARCH_22.read_text())["trials"]
    return {f"search #{t['number']}": t["changes"] for t in trials if t["number"] == number}


SETTINGS_22: dict[str, dict[str, Any]] = {BASELINE: {}, **_search_choice()}
#: round 23: round 22's best trial under round 9's conditions (its objective -3.50), taken to held-out seeds
SETTINGS_23: dict[str, dict[str, Any]] = {BASELINE: {}, **_search_trial(70)}
#: round 24: search #70 with ε_f, the fixed actions tried at random in continuous mode (smallest first)
_SEARCH_70 = SETTINGS_23.get("search #70", {})
SETTINGS_24: dict[str, dict[str, Any]] = {BASELINE: {}, **SETTINGS_23}
for _eps in (0.05, 0.1, 0.2):
    SETTINGS_24[f"search #70, ε_f={_eps:g}"] = {**_SEARCH_70, "fixed_action_exploration": _eps}
SETTINGS_24["search #70, ε_f 0.2→0"] = {**_SEARCH_70, "fixed_action_exploration": ("linear", 0.2)}
#: round 25: the tuned entry and search #70 on 60 fresh held-out seeds (a measurement of collisions)
SETTINGS_25: dict[str, dict[str, Any]] = dict(SETTINGS_23)
#: round 26: the tuned entry and search #70 on 60 fresh held-out seeds, under the revised collision condition
SETTINGS_26: dict[str, dict[str, Any]] = dict(SETTINGS_23)
#: round 28: round 27's search's choice, if any, against the tuned entry (search #70) on fresh held-out seeds
SETTINGS_28: dict[str, dict[str, Any]] = {BASELINE: {}, **_search_choice(27)}
#: round 29: search #70 (the tuned entry) with finer fixed actions; M = 9, 13, 25 keep the reflex's five
#: actions (0°, ±15°, ±30°) among theirs, 13 puts one on the straight band's edge (±5°); fewest actions first
SETTINGS_29: dict[str, dict[str, Any]] = {BASELINE: {}}
for _m in (9, 13, 25):
    SETTINGS_29[f"M={_m}"] = {"n_actions": _m}
#: round 30: ε_f drawn next to the executed action (``fixed_action_exploration_radius`` r_f), on the five
#: actions (r_f = 1: the next one, 15° away) and on round 29's M = 25 (r_f = 2: within 5°); smallest ε_f first
SETTINGS_30: dict[str, dict[str, Any]] = {BASELINE: {}, "M=25": SETTINGS_29["M=25"]}
SETTINGS_30["ε_f=0.1 r_f=1"] = {"fixed_action_exploration": 0.1, "fixed_action_exploration_radius": 1}
for _eps in (0.05, 0.1, 0.2):
    SETTINGS_30[f"M=25, ε_f={_eps:g} r_f=2"] = {
        "n_actions": 25,
        "fixed_action_exploration": _eps,
        "fixed_action_exploration_radius": 2,
    }
#: the entry ``-conf tuned`` held before round 26 (tune_caq's trial caq-furnished-v1-f#57, which the discrete
#: entries keep): issue 20's reference for the failures while learning ("no more than today's tuned CAQ")
BEFORE_26 = "tuned before round 26"


def _before_26() -> dict[str, Any]:
    # tune_caq's choice (as its report records it) in continuous mode, every option of search #70 back at its
    # default: the entry -conf tuned held before round 26 (and its discrete entries until round 32)
    from benchmarks.runner.zoo import tune_caq_choice

    defaults = {"neighbor_smoothing": 0.0, "reflex_as_action": False, "reflex_action_lead": None}
    return {**defaults, "reflex_yields_at_failures": False, **tune_caq_choice()[1]}


#: round 31: ε_f on search #70 with ``insert_at_exploratory_failures=False`` (an explored failure makes no
#: unit inside a field), beside the entry before round 26, whose failures while learning are the limit
_NO_UNITS = {"insert_at_exploratory_failures": False}
SETTINGS_31: dict[str, dict[str, Any]] = {BASELINE: {}, BEFORE_26: _before_26()}
for _eps in (0.05, 0.1):
    SETTINGS_31[f"ε_f={_eps:g}, no units at explored failures"] = {
        "fixed_action_exploration": _eps,
        **_NO_UNITS,
    }
SETTINGS_31["ε_f 0.2→0, no units at explored failures"] = {
    "fixed_action_exploration": ("linear", 0.2),
    **_NO_UNITS,
}
SETTINGS_31["M=25, ε_f=0.1 r_f=2, no units at explored failures"] = {
    **SETTINGS_30["M=25, ε_f=0.1 r_f=2"],
    **_NO_UNITS,
}
#: round 32: search #70 in discrete mode (its settings over the discrete entry, whose action_mode stays),
#: against the discrete entry, on WallFollowingDiscrete-v1 and WallFollowingFurnishedDiscrete-v1
SETTINGS_32: dict[str, dict[str, Any]] = {BASELINE: {}, "search #70": dict(_SEARCH_70)}
#: round 33: search #70 without the section-3.2 blend (κ = 0: the best action executed exactly, as round 32's
#: discrete mode does), against the tuned entry on fresh held-out seeds, no screen
SETTINGS_33: dict[str, dict[str, Any]] = {BASELINE: {}, "search #70, κ=0": {"blend_scale": 0.0}}
#: round 34: round 33's setting again on fresh seeds, with round 31's cap on the failures while learning
SETTINGS_34: dict[str, dict[str, Any]] = {
    BASELINE: {},
    BEFORE_26: _before_26(),
    **dict(list(SETTINGS_33.items())[1:]),
}
#: round 41: the tuned entry (κ = 0 since round 34) with round 29's finer fixed actions, executed exactly
SETTINGS_41: dict[str, dict[str, Any]] = {BASELINE: {}, BEFORE_26: _before_26()}
for _m in (9, 13, 25):
    SETTINGS_41[f"M={_m}"] = {"n_actions": _m}
#: rounds whose rule limits the failures while learning by this setting's, not the tuned entry's
FAILURE_REFERENCE = {31: BEFORE_26, 34: BEFORE_26, 41: BEFORE_26}
#: the held-out seeds of a round's confirmation, when not ``CONFIRM_SEEDS``
ROUND_CONFIRM_SEEDS = {
    8: range(2010, 2040),
    9: range(2040, 2070),
    10: range(2070, 2100),
    13: range(2100, 2130),
    14: range(2130, 2160),
    15: range(2160, 2190),
    17: range(2190, 2220),
    18: range(2220, 2250),
    19: range(2250, 2280),
    20: range(2280, 2310),
    21: range(2310, 2340),
    22: range(2340, 2370),
    23: range(2370, 2400),
    24: range(2400, 2430),
    25: range(2430, 2490),
    26: range(2490, 2550),
    28: range(2550, 2610),
    29: range(2610, 2670),
    30: range(2670, 2730),
    31: range(2730, 2790),
    32: range(2790, 2850),
    33: range(2850, 2910),
    34: range(2910, 2970),
    41: range(2970, 3030),
}
#: rounds whose screen runs both rooms, the rule's conditions holding in each
TWO_ROOM_SCREENS = {
    r: "WallFollowingFurnished-v1" for r in (9, 10, 13, 14, 15, 17, 19, 20, 24, 29, 30, 31, 41)
}
TWO_ROOM_SCREENS[32] = "WallFollowingFurnishedDiscrete-v1"  # round 32 runs the discrete rooms
ROUNDS = {
    1: SETTINGS,
    2: SETTINGS_2,
    3: SETTINGS_3,
    4: SETTINGS_4,
    5: SETTINGS_5,
    6: SETTINGS_6,
    7: SETTINGS_7,
    8: SETTINGS_8,
    9: SETTINGS_9,
    10: SETTINGS_10,
    13: SETTINGS_13,
    14: SETTINGS_14,
    15: SETTINGS_15,
    17: SETTINGS_17,
    18: SETTINGS_18,
    19: SETTINGS_19,
    20: SETTINGS_20,
    21: SETTINGS_21,
    22: SETTINGS_22,
    23: SETTINGS_23,
    24: SETTINGS_24,
    25: SETTINGS_25,
    26: SETTINGS_26,
    28: SETTINGS_28,
    29: SETTINGS_29,
    30: SETTINGS_30,
    31: SETTINGS_31,
    32: SETTINGS_32,
    33: SETTINGS_33,
    34: SETTINGS_34,
    41: SETTINGS_41,
}
