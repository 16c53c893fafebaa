"""Input checks of ContinuousActionQ's options beyond the paper, alone and together (docs/algorithm.md,
"Options beyond the paper"); ``sb3_cq.common.validation`` checks the paper's hyperparameters, the spaces,
the observations and the reflex. Every check raises a ``ValueError`` (``TypeError`` for a value of the wrong
kind) whose message names the option, the value received and what is expected.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from numbers import Integral, Real
from typing import Any

import numpy as np

from sb3_cq.common.values import MAX_INITIAL_Q, NO_REFLEX, bounded, brief, scheduled
from sb3_cq.learners.replay import MAX_REPLAY_SIZE, MAX_REPLAY_UPDATES

__all__ = [
    "MAX_NEIGHBOR_SMOOTHING",
    "blend_scale_at",
    "check_failure_field",
    "check_neighbor_smoothing",
    "check_options",
    "check_reflex_advice",
    "check_reflex_column",
    "check_reflex_refinement",
    "check_replay",
    "exploration_bonus_at",
    "fixed_action_exploration_at",
]

MAX_NEIGHBOR_SMOOTHING = 10.0  # ς: beyond it exp(−1 / (2ς²)) > 0.995, the blend is a plain mean


def blend_scale_at(blend_scale: Any, progress_remaining: float) -> float:
    """κ, the scale of the section-3.2 blend weights, at ``progress_remaining``: ``blend_scale`` itself (a
    number) or its value (an SB3 schedule of the remaining progress), checked to be a finite number in [0, 1].

    :raises ValueError: naming the value (and the progress for a schedule)
    """
    value, where = scheduled("blend_scale", "κ", blend_scale, progress_remaining)
    # typeshed's numbers.Real lacks the reflected comparisons (__gt__, __ge__) float's need
    if isinstance(value, bool) or not isinstance(value, Real) or not 0.0 <= value <= 1.0:  # type: ignore[operator]
        raise ValueError(
            f"{where} is {brief(value)}: expected a number in [0, 1] (κ: the blend weights are κ / (2 + d²),"
            " section 3.2 with κ = 1; 0 gives the discrete action a_l itself)"
        )
    return float(value)


def exploration_bonus_at(exploration_bonus: Any, progress_remaining: float) -> float:
    """c, the coefficient of the count bonus c / √(1 + N(i, ϱ)) of the selection, at ``progress_remaining``:
    ``exploration_bonus`` itself (a number) or its value (an SB3 schedule of the remaining progress), checked
    to be a finite number >= 0.

    :raises ValueError: naming the value (and the progress for a schedule)
    """
    value, where = scheduled("exploration_bonus", "c", exploration_bonus, progress_remaining)
    # typeshed's numbers.Real lacks the reflected comparisons (__gt__, __ge__) float's need
    if isinstance(value, bool) or not isinstance(value, Real) or not 0.0 <= value < math.inf:  # type: ignore[operator]
        raise ValueError(
            f"{where} is {brief(value)}: expected a finite number >= 0 (c: the selection's scores are"
            " Q(i, ϱ) + c / √(1 + N(i, ϱ)); 0 is the paper's selection)"
        )
    return float(value)


def fixed_action_exploration_at(fixed_action_exploration: Any, progress_remaining: float) -> float:
    """ε_f, the chance of a random fixed action in continuous mode with the reflex's column, at
    ``progress_remaining``: ``fixed_action_exploration`` itself (a number) or its value (an SB3 schedule of
    the remaining progress), checked to be a finite number in [0, 1].

    :raises ValueError: naming the value (and the progress for a schedule)
    """
    name = "fixed_action_exploration"
    value, where = scheduled(name, "ε_f", fixed_action_exploration, progress_remaining)
    # typeshed's numbers.Real lacks the reflected comparisons (__gt__, __ge__) float's need
    if isinstance(value, bool) or not isinstance(value, Real) or not 0.0 <= value <= 1.0:  # type: ignore[operator]
        raise ValueError(
            f"{where} is {brief(value)}: expected a number in [0, 1] (ε_f: the chance that a step takes one"
            " of the M fixed actions at random; 0 is the paper's selection)"
        )
    return float(value)


def check_reflex_refinement(reflex_refinement: Any) -> None:
    """τ of ``reflex_refinement``: a finite number in [0, 1) (0: the paper's map)."""
    why = "reflex_refinement (τ) must be in [0, 1): a fraction of the receptive field's radius k_r (0: off)"
    bounded("reflex_refinement", reflex_refinement, lambda tau: 0.0 <= tau < 1.0, why)


def check_replay(replay_size: Any, replay_updates: Any) -> None:
    """K = ``replay_size`` and n = ``replay_updates`` (sb3_cq.learners.replay, Lin 1992): integers, both 0
    (the paper: no replay) or both > 0, K at most ``MAX_REPLAY_SIZE`` and n at most ``MAX_REPLAY_UPDATES``."""
    for name, value, high in (
        ("replay_size", replay_size, MAX_REPLAY_SIZE),
        ("replay_updates", replay_updates, MAX_REPLAY_UPDATES),
    ):
        if isinstance(value, bool) or not isinstance(value, Integral) or not 0 <= int(value) <= high:
            raise ValueError(f"{name} must be an integer in [0, {high:,}], got {brief(value)}")
    if (replay_size == 0) != (replay_updates == 0):
        raise ValueError(
            f"replay_size (K, the transitions kept) and replay_updates (n, replays after each step) must both"
            f" be 0 (no replay, the paper) or both > 0, got replay_size={replay_size},"
            f" replay_updates={replay_updates}"
        )


def check_neighbor_smoothing(neighbor_smoothing: Any) -> None:
    """ς of ``neighbor_smoothing``: a finite number in [0, 10] (0: the nearest unit alone, the paper)."""
    why = (
        "neighbor_smoothing (ς) must be in [0, 10]: the Gaussian width σ of the blend over a unit and its"
        " neighbours in units of the unit's distance to its nearest neighbour (0: off, the paper's"
        " nearest unit alone; beyond 10 it is close to a plain mean)"
    )
    bounded("neighbor_smoothing", neighbor_smoothing, lambda s: 0.0 <= s <= MAX_NEIGHBOR_SMOOTHING, why)


def check_reflex_advice(reflex_advice: Any) -> None:
    """ω of ``reflex_advice``: a finite number in [0, MAX_INITIAL_Q] (0: the paper's selection)."""
    why = (
        "reflex_advice (ω) must be in [0, 1e6]: the advice potential Φ(x, ϱ) = ω added to the Q-value of"
        " the reflex's action at x when selecting (0: off, the paper's selection)"
    )
    bounded("reflex_advice", reflex_advice, lambda omega: 0.0 <= omega <= MAX_INITIAL_Q, why)


def check_failure_field(name: str, symbol: str, value: Any) -> float:
    """ϕ of ``failure_field`` or ϕ_p of ``predict_failure_field``: a finite number in (0, 1]."""
    why = f"{name} ({symbol}) must be in (0, 1]: the field of a unit made at a failure state is {symbol} k_r"
    return bounded(name, value, lambda phi: 0.0 < phi <= 1.0, why)


def check_options(hyperparameters: Mapping[str, Any]) -> None:
    """Check ContinuousActionQ's options beyond the paper, alone and together: ``reflex_refinement``,
    ``neighbor_smoothing``, ``exploration_bonus``, ``replay_size`` / ``replay_updates`` and
    ``reflex_advice``, and refuse the combinations the learner does not implement.

    :param hyperparameters: ContinuousActionQ's arguments by name.
    :raises ValueError: naming the option (or both options of a combination)
    """
    smoothing, bonus = hyperparameters["neighbor_smoothing"], hyperparameters["exploration_bonus"]
    replay, advice = hyperparameters["replay_size"], hyperparameters["reflex_advice"]
    check_reflex_refinement(hyperparameters["reflex_refinement"])
    check_neighbor_smoothing(smoothing)
    exploration_bonus_at(bonus, 1.0)
    check_replay(replay, hyperparameters["replay_updates"])
    check_reflex_advice(advice)
    phi = check_failure_field("failure_field", "ϕ", hyperparameters["failure_field"])
    if hyperparameters["predict_failure_field"] is not None:  # ϕ_p: None (ϕ) or in (0, 1]
        phi = min(
            phi, check_failure_field("predict_failure_field", "ϕ_p", hyperparameters["predict_failure_field"])
        )
    if phi < 1.0 and (smoothing or replay):
        name = "failure_field" if hyperparameters["failure_field"] < 1.0 else "predict_failure_field"
        raise ValueError(f"{name} cannot be combined with neighbor_smoothing or replay: they read k_r")
    if not isinstance(hyperparameters["insert_at_failures"], bool | np.bool_):
        raise TypeError(
            "insert_at_failures must be True (the paper: a unit at every failure state) or False, got"
            f" {brief(hyperparameters['insert_at_failures'])}"
        )
    explored = hyperparameters["insert_at_exploratory_failures"]
    if not isinstance(explored, bool | np.bool_):
        raise TypeError(f"insert_at_exploratory_failures must be True or False, got {brief(explored)}")
    if not explored and not hyperparameters["insert_at_failures"]:
        raise ValueError(
            "insert_at_exploratory_failures=False keeps the units at greedy failures only: with"
            " insert_at_failures=False no failure inserts one inside a field already"
        )
    column = check_reflex_column(hyperparameters)
    smooth, count, advised = "neighbor_smoothing", "exploration_bonus", "reflex_advice"
    replays = "replay_size/replay_updates"
    column_name, none = "reflex_as_action", "reflex='none'"
    on = {smooth: smoothing, count: bonus, replays: replay, advised: advice, column_name: column}
    on[none] = hyperparameters["reflex"] == NO_REFLEX  # each option that cannot go with every other: set?
    refused = (  # (option, option, why they cannot be combined)
        (smooth, count, "the smoothed selection does not add the count bonus"),
        (smooth, replays, "a replay updates the nearest unit's Q alone, not the smoothed blend"),
        (advised, smooth, "the advised selection reads the nearest unit's Q-values alone"),
        (advised, count, "the advised selection adds no count bonus"),
        (advised, replays, "a replay's target would not see the advice"),
        (advised, none, "the advice favours the reflex's action"),
        (column_name, count, "the count bonus is not kept for the reflex's column"),
        (column_name, replays, "a replayed transition does not record the reflex's action"),
        (column_name, advised, "both read the reflex in the situation itself: choose one"),
        (column_name, none, "the reflex's column needs a reflex"),
    )
    for first, second, why in refused:
        if on[first] and on[second]:
            why = f"{why} (set one of them to its default)"
            raise ValueError(f"{first} and {second} cannot be combined: {why}")


def check_reflex_column(hyperparameters: Mapping[str, Any]) -> bool:
    """Check ``reflex_as_action`` and the options of R's column (``sb3_cq.learners.reflex_column``):
    ``reflex_action_lead`` μ, ``reflex_lead_at_failures`` and ``reflex_yields_at_failures``.

    :param hyperparameters: ContinuousActionQ's arguments by name.
    :return: whether the reflex's column is on
    :raises ValueError: naming the option (TypeError for a value of the wrong kind)
    """
    column = hyperparameters["reflex_as_action"]
    if not isinstance(column, bool | np.bool_):
        raise TypeError(
            "reflex_as_action must be False (the paper: M fixed actions) or True (the reflex as one more"
            f" action), got {brief(column)}"
        )
    lead = hyperparameters["reflex_action_lead"]
    if lead is not None:
        if not column:
            raise ValueError("reflex_action_lead (μ) is R's lead: it needs reflex_as_action=True")
        why = "reflex_action_lead (μ) must be in (0, 1e6] or None: R starts at k_q + μ"
        bounded("reflex_action_lead", lead, lambda mu: 0.0 < mu <= MAX_INITIAL_Q, why)
    at_failures = hyperparameters["reflex_lead_at_failures"]
    if not isinstance(at_failures, bool | np.bool_):
        raise TypeError(f"reflex_lead_at_failures must be True or False, got {brief(at_failures)}")
    if not at_failures and lead is None:
        raise ValueError("reflex_lead_at_failures=False takes R's lead μ away: it needs reflex_action_lead")
    yields = hyperparameters["reflex_yields_at_failures"]
    if not isinstance(yields, bool | np.bool_):
        raise TypeError(f"reflex_yields_at_failures must be True or False, got {brief(yields)}")
    if yields and not column:
        raise ValueError(
            "reflex_yields_at_failures closes R's lead at failures: it needs reflex_as_action=True"
        )
    tries = hyperparameters["fixed_action_exploration"]
    if callable(tries) or fixed_action_exploration_at(tries, 1.0) > 0.0:
        fixed_action_exploration_at(tries, 1.0)  # a schedule's first value checked too
        if not column:
            raise ValueError("fixed_action_exploration (ε_f) tries the fixed actions R hides: it needs"
                             " reflex_as_action=True")  # fmt: skip
        if hyperparameters["action_mode"] != "continuous":
            raise ValueError(
                "fixed_action_exploration (ε_f) is the continuous mode's exploration: in discrete mode"
                " exploration_rate (ε) already draws over the M fixed actions and R"
            )
    radius = hyperparameters["fixed_action_exploration_radius"]
    if radius is not None:
        if isinstance(radius, bool | np.bool_) or not isinstance(radius, Integral) or radius < 1:
            raise ValueError(
                "fixed_action_exploration_radius (r_f) must be an integer >= 1 (how many fixed actions away"
                f" from the executed one ε_f may draw) or None (all M), got {brief(radius)}"
            )
        if not (callable(tries) or fixed_action_exploration_at(tries, 1.0) > 0.0):
            raise ValueError(
                "fixed_action_exploration_radius (r_f) says where ε_f draws: it needs"
                " fixed_action_exploration > 0 (or a schedule)"
            )
    check_draw_options(hyperparameters)
    return bool(column)


#: the options that act on ε_f's draws: (name, what it does with a draw, what it reads)
_DRAW_OPTIONS = (
    ("fixed_action_optimism", "lifts a fixed action when ε_f first draws it", "the unit's own Q(i, R)"),
    ("fixed_action_sample_average", "averages the TD targets of ε_f's draws", "the unit's own Q(i, a)"),
)


def check_draw_options(hyperparameters: Mapping[str, Any]) -> None:
    """Check ``fixed_action_optimism`` (``sb3_cq.learners.reflex_column.lift_untried``) and
    ``fixed_action_sample_average`` (``average_explored``): bools, on only with ε_f (which already needs R, in
    continuous mode) and not with ``neighbor_smoothing``.

    :param hyperparameters: ContinuousActionQ's arguments by name.
    :raises ValueError: naming the option (TypeError for a value of the wrong kind)
    """
    tries = hyperparameters["fixed_action_exploration"]
    for name, does, reads in _DRAW_OPTIONS:
        on = hyperparameters[name]
        if not isinstance(on, bool | np.bool_):
            raise TypeError(f"{name} must be True or False, got {brief(on)}")
        if not on:
            continue
        if not (callable(tries) or fixed_action_exploration_at(tries, 1.0) > 0.0):
            raise ValueError(f"{name} {does}: it needs fixed_action_exploration > 0 (or a schedule)")
        if hyperparameters["neighbor_smoothing"]:
            raise ValueError(
                f"{name} and neighbor_smoothing cannot be combined: it reads {reads}, not the smoothed row"
                " (set one of them to its default)"
            )
    if hyperparameters["fixed_action_optimism"] and hyperparameters["fixed_action_sample_average"]:
        raise ValueError(
            "fixed_action_optimism and fixed_action_sample_average cannot be combined: both count ε_f's"
            " draws in itpm.visits, one at the draw and one at its TD update (set one of them to its default)"
        )
