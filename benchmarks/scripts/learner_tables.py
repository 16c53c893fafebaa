"""The tables and rules of ``benchmarks.scripts.learner_options`` (issue 20): a round's report table, the
diagnosis table, the rule of choice of a screen, the confirmation rule and the paired test against the
reflex, each as the module docstring of ``learner_options`` (the protocols) states it. Moved here unchanged
from that script when round 24 was added (it had passed 600 lines).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats

from benchmarks.scripts.learner_rounds import BASELINE
from benchmarks.scripts.regime import EVAL_SEEDS as EVAL_EPISODES

STEPS = 10_000  # learning steps of every run of every round


def collision_count(rows: list[dict[str, Any]]) -> float:
    """The collisions of these runs, learning and evaluation: a run's evaluation collisions are its mean per
    episode times the episodes (``benchmarks.scripts.regime``'s). Before round 25 the reports summed the
    means themselves, so an evaluation collision counted 0.1 and the table's rounded cell could hide it (the
    rules read the sum, ``== 0``, and were not affected)."""
    return float(sum(r["learn_collisions"] + r["eval"]["collisions"] * EVAL_EPISODES for r in rows))


def diagnosis_table(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    lines = [
        "",
        "| setting | straight steps (a within ±5°) | steps where l is the reflex's action"
        " | the reflex's straight share in the same situations"
        " | units whose greedy action is the reflex's at their centre | units"
        " | (unit, action) pairs ever selected (counted with the bonus only) | units made at a failure"
        " | steps classified by a unit made at a failure | straight on those steps"
        " | straight on the others |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        mean = {key: np.mean([r[key] for r in rows]) for key in rows[0] if key not in ("setting", "seed")}
        tried = "" if np.isnan(mean["tried"]) else f"{100 * mean['tried']:.1f}%"
        lines.append(
            f"| {name} | {100 * mean['straight']:.1f}% | {100 * mean['agree']:.1f}% "
            f"| {100 * mean['reflex_straight']:.1f}% | {100 * mean['units_reflex']:.1f}%"
            f" | {mean['units']:.0f} | {tried} | {100 * mean['units_at_failures']:.1f}%"
            f" | {100 * mean['failure_unit_steps']:.1f}% | {100 * mean['failure_unit_straight']:.1f}%"
            f" | {100 * mean['other_straight']:.1f}% |"
        )
    return lines


def _column(rows: list[dict[str, Any]], key: str) -> np.ndarray:
    part, _, field = key.partition(".")
    return np.array([r[part][field] if field else r[part] for r in rows], dtype=float)


def table(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    """One row per setting: per-seed means ± std, Welch's p against the baseline, and the cost."""
    lines = [
        "| setting | eval reward | p reward | eval failures | eval steer [deg] | failures while learning "
        "| p failures | collisions (learn + eval) | units | learn() CPU steps/s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    base = [r for r in results if r["setting"] == BASELINE]

    def p(key: str, rows: list[dict[str, Any]]) -> str:
        if rows[0]["setting"] == BASELINE or len(rows) < 2:
            return ""
        return f"{stats.ttest_ind(_column(rows, key), _column(base, key), equal_var=False).pvalue:.3g}"

    reflex = _column(base, "reflex.reward")
    lines.insert(0, "")
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        if not rows:
            continue

        def cell(key: str, rows: list[dict[str, Any]] = rows) -> str:
            v = _column(rows, key)
            return f"{v.mean():.2f} ± {v.std(ddof=1) if len(v) > 1 else 0.0:.2f}"

        collisions = collision_count(rows)
        speed = np.mean([STEPS / r["learn_cpu_seconds"] for r in rows])
        lines.append(
            f"| {name} | {cell('eval.reward')} | {p('eval.reward', rows)} | {cell('eval.failures')} "
            f"| {cell('eval.steer')} | {cell('learn_failures_total')} | {p('learn_failures_total', rows)} "
            f"| {collisions:.0f} | {np.mean([r['units'] for r in rows]):.0f} | {speed:,.0f} |"
        )
    lines.insert(
        0,
        f"The reflex alone on the same evaluation episodes: reward {reflex.mean():.2f} ± "
        f"{reflex.std(ddof=1):.2f}, failures {_column(base, 'reflex.failures').mean():.2f}, steering "
        f"{_column(base, 'reflex.steer').mean():.0f} deg per episode.",
    )
    return lines


def _admissible(results: list[dict[str, Any]], name: str, reference: str = BASELINE) -> bool:
    # the rule's conditions in one room: mean failures while learning at most the reference's (the tuned
    # entry's, or round 31's BEFORE_26), no collision
    base = [r for r in results if r["setting"] == reference]
    rows = [r for r in results if r["setting"] == name]
    collisions = collision_count(rows)
    limit = _column(base, "learn_failures_total").mean()
    return collisions == 0 and _column(rows, "learn_failures_total").mean() <= limit


def choose(
    results: list[dict[str, Any]],
    names: list[str],
    also: list[dict[str, Any]] | None = None,
    reference: str = BASELINE,
) -> str:
    """The protocol's rule of choice (the module docstring); ``also``: the other room's results, where the
    conditions must hold too (round 9); ``reference``: the setting whose failures while learning are the
    limit (round 31: the entry before round 26, itself no candidate)."""
    best, best_reward = BASELINE, -np.inf
    for name in names:  # in SETTINGS order: the paper's κ first, so a tie keeps the larger κ
        if name == reference != BASELINE:
            continue
        reward = _column([r for r in results if r["setting"] == name], "eval.reward").mean()
        fits = _admissible(results, name, reference) and (also is None or _admissible(also, name, reference))
        if fits and reward > best_reward:
            best, best_reward = name, reward
    return best


COLLISIONS_FROM_ROUND = 25  # confirm reports from this round on also compare the runs that collided


def collision_runs(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    """Round 25's test: each setting's runs with at least one collision (learning or evaluation), and
    Fisher's exact test (two-sided) of the second setting's proportion against the first's."""
    counts = []
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        hit = sum((r["learn_collisions"] + r["eval"]["collisions"]) > 0 for r in rows)
        counts.append((name, hit, len(rows)))
    (_, a, n), (_, b, m) = counts[0], counts[-1]
    p = stats.fisher_exact([[a, n - a], [b, m - b]]).pvalue
    said = "; ".join(f"{name}: {hit} of {runs}" for name, hit, runs in counts)
    return ["", f"Runs with a collision (learning or evaluation): {said}; Fisher's exact test p {p:.3g}."]


#: rounds whose rule of choice is for steering (round 24): the setting whose reward the choice must match
STEERING_RULE = {24: "search #70"}


def choose_straighter(
    results: list[dict[str, Any]], names: list[str], also: list[dict[str, Any]], reference: str
) -> str:
    """Round 24's rule: among the settings besides the tuned entry and ``reference`` that meet round 9's
    conditions in both rooms (``also``: the other room's results) and whose mean room reward is at least
    ``reference``'s, the lowest mean evaluation steering in the room (a tie to the one listed first);
    ``reference`` when none qualifies."""
    floor = _column([r for r in results if r["setting"] == reference], "eval.reward").mean()
    best, best_steer = reference, np.inf
    for name in names:
        if name in (BASELINE, reference):
            continue
        rows = [r for r in results if r["setting"] == name]
        fits = _admissible(results, name) and _admissible(also, name)
        steer = _column(rows, "eval.steer").mean()
        if fits and _column(rows, "eval.reward").mean() >= floor and steer < best_steer:
            best, best_steer = name, steer
    return best


def confirmed(results: list[dict[str, Any]], choice: str, reference: str = BASELINE) -> str:
    """The protocol's confirmation rule (the module docstring), as a sentence; the failures while learning
    against ``reference``'s (round 31: the entry before round 26)."""
    base = [r for r in results if r["setting"] == BASELINE]
    limit = [r for r in results if r["setting"] == reference]
    rows = [r for r in results if r["setting"] == choice]
    reward, base_reward = _column(rows, "eval.reward"), _column(base, "eval.reward")
    p = stats.ttest_ind(reward, base_reward, equal_var=False).pvalue
    higher = reward.mean() > base_reward.mean() and p < 0.05
    failures = _column(rows, "learn_failures_total").mean() <= _column(limit, "learn_failures_total").mean()
    collisions = collision_count(rows)
    verdict = "confirmed" if higher and failures and collisions == 0 else "not confirmed"
    than = "" if reference == BASELINE else f" than {reference}'s"
    return (
        "Confirmation rule: evaluation reward higher at Welch's p < 0.05:"
        f" {'yes' if higher else 'no'} (p {p:.3g});"
        f" failures while learning not higher{than}:"
        f" {'yes' if failures else 'no'}; collisions: {collisions:.0f}."
        f" **{choice}: {verdict}.**"
    )


#: rounds whose confirmation is for steering (round 33): :func:`confirmed_straighter` in place of confirmed
STEERING_CONFIRMATIONS = (33, 34)


def confirmed_straighter(results: list[dict[str, Any]], choice: str, reference: str = BASELINE) -> str:
    """Round 33's confirmation rule, as a sentence: evaluation steering lower than the tuned entry's at
    Welch's p < 0.05, mean evaluation reward not lower, failures while learning not higher than
    ``reference``'s (round 34: the entry before round 26, round 31's cap), no collision."""
    base = [r for r in results if r["setting"] == BASELINE]
    limit = [r for r in results if r["setting"] == reference]
    rows = [r for r in results if r["setting"] == choice]
    steer, base_steer = _column(rows, "eval.steer"), _column(base, "eval.steer")
    p = stats.ttest_ind(steer, base_steer, equal_var=False).pvalue
    lower = steer.mean() < base_steer.mean() and p < 0.05
    reward = _column(rows, "eval.reward").mean() >= _column(base, "eval.reward").mean()
    failures = _column(rows, "learn_failures_total").mean() <= _column(limit, "learn_failures_total").mean()
    collisions = collision_count(rows)
    verdict = "confirmed" if lower and reward and failures and collisions == 0 else "not confirmed"
    than = "" if reference == BASELINE else f" than {reference}'s"
    return (
        "Confirmation rule (round 33): evaluation steering lower at Welch's p < 0.05:"
        f" {'yes' if lower else 'no'} (p {p:.3g});"
        f" mean evaluation reward not lower: {'yes' if reward else 'no'};"
        f" failures while learning not higher{than}: {'yes' if failures else 'no'};"
        f" collisions: {collisions:.0f}. **{choice}: {verdict}.**"
    )


PAIRED_FROM_ROUND = 21  # confirm reports from this round on also test each setting against the reflex


def against_reflex(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    """Round 21's test, one sentence per setting: its per-seed evaluation reward and failures against the
    reflex's on the same evaluation episodes, paired t-test over the seeds (two-sided)."""
    lines = ["", "Against the reflex alone on the same evaluation episodes (paired t-test over the seeds):"]
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        gain = _column(rows, "eval.reward") - _column(rows, "reflex.reward")
        fewer = _column(rows, "reflex.failures") - _column(rows, "eval.failures")
        p_gain = stats.ttest_rel(_column(rows, "eval.reward"), _column(rows, "reflex.reward")).pvalue
        p_fewer = stats.ttest_rel(_column(rows, "eval.failures"), _column(rows, "reflex.failures")).pvalue
        beats = gain.mean() > 0 and p_gain < 0.05 and fewer.mean() > 0 and p_fewer < 0.05
        lines.append(
            f"- {name}: reward {gain.mean():+.2f} (p {p_gain:.3g}), failures {-fewer.mean():+.2f} an episode"
            f" (p {p_fewer:.3g}): **beats the reflex in both at p < 0.05: {'yes' if beats else 'no'}.**"
        )
    return lines
