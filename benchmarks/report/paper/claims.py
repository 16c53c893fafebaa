"""The claims the paper makes about figures 3, 4, 5 and 7, each decided by its written criterion."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from benchmarks import stats as st
from benchmarks.report.comparison import Claim, Comparison, better, compare
from benchmarks.report.data import METRICS
from benchmarks.report.text import fmt, fmt_p, verdict
from benchmarks.suites.paper import VARIANTS, variant_group

if TYPE_CHECKING:
    from benchmarks.report.paper.core import PaperReport


def _b_better(res, metric, where, alpha) -> tuple[bool, Comparison]:
    """(2) better than (1)? (the figures number the paper's favourite second, except figure 5/7)"""
    c = res[(metric, where)]
    flipped = Comparison(c.b, c.a, st.welch_t(c.b, c.a), st.student_t(c.b, c.a))
    return better(metric, flipped, alpha), flipped


def _a_better(res, metric, where, alpha) -> tuple[bool, Comparison]:
    c = res[(metric, where)]
    return better(metric, c, alpha), c


def _claim_pair(rep: PaperReport, src, text, res, metrics, where, alpha, which) -> None:
    oks, meas, ps = [], [], []
    for m in metrics:
        ok, c = (_b_better if which == "b" else _a_better)(res, m, where, alpha)
        if which == "any":  # a significant difference, whichever way
            ok = c.welch.p_value < alpha
        oks.append(ok)
        meas.append(f"{m}: {fmt(np.mean(c.a))} vs {fmt(np.mean(c.b))}")
        ps.append(f"{m} {fmt_p(c.welch.p_value)}")
    crit = f"{where} performance (mean of {rep.window} episodes per run), Welch p < {alpha}" + (
        "" if which == "any" else ", in the claimed direction"
    )
    rep.claims.append(Claim(src, text, "; ".join(meas), "; ".join(ps), verdict(all(oks)), crit))


def claims_fig3(rep: PaperReport, r) -> None:
    _claim_pair(
        rep,
        "§4 fig. 3",
        "discounted: continuous beats discrete in failures and reward at the end",
        r,
        ("failures", "reward"),
        "final",
        0.001,
        "b",
    )
    _claim_pair(
        rep,
        "§4 fig. 3",
        "discounted: continuous beats discrete from the very beginning",
        r,
        ("failures", "reward"),
        "initial",
        0.05,
        "b",
    )
    c = r[("steer", "final")]
    per_step = -c.diff / 250.0  # (2) continuous minus (1) discrete, per step [deg]
    rep.claims.append(
        Claim(
            "§4 fig. 3",
            "continuous steers slightly over 1° more per step than discrete (discounted)",
            f"{fmt(per_step, 3)}° per step more (final)",
            fmt_p(c.welch.p_value),
            verdict(1.0 <= per_step <= 2.0 and c.welch.p_value < 0.05),
            "final steer difference per step in [1, 2]°, Welch p < 0.05",
        )
    )
    ua = rep.d.summary(rep.vg("discrete", "discounted"))["n_units"].to_numpy(float)
    ub = rep.d.summary(rep.vg("continuous", "discounted"))["n_units"].to_numpy(float)
    cu = compare(ua, ub)
    ratio = float(np.mean(ua) / np.mean(ub)) if np.mean(ub) > 0 else float("nan")
    rep.claims.append(
        Claim(
            "§4 fig. 3",
            "both discounted methods create approximately the same number of units",
            f"discrete {fmt(np.mean(ua), 1)} vs continuous {fmt(np.mean(ub), 1)} units (ratio {fmt(ratio)})",
            fmt_p(cu.welch.p_value) if cu else "n/a",
            verdict(0.8 <= ratio <= 1.25),
            "ratio of mean units at the end in [0.8, 1.25]",
        )
    )
    rep.claims.append(
        Claim(
            "§4 fig. 3",
            "the discrete version creates more units, as it leaves the lane more often",
            f"{fmt(np.mean(ua), 1)} vs {fmt(np.mean(ub), 1)} units",
            fmt_p(cu.welch.p_value) if cu else "n/a",
            verdict(bool(cu) and cu.diff > 0 and cu.welch.p_value < 0.05),
            "discrete > continuous, Welch p < 0.05",
        )
    )
    fracs = []
    for am, rm in VARIANTS:
        u = rep.curves(rep.vg(am, rm), "units_created")
        if u.size:
            quarter = max(1, u.shape[1] // 4)
            fracs.append(float(np.nansum(u[:, :quarter]) / max(np.nansum(u), 1e-12)))
    rep.claims.append(
        Claim(
            "§4 fig. 3",
            "most units are added at the early stages of learning",
            "share of units created in the first quarter of learning: "
            + ", ".join(
                f"{variant_group(*v)[4:]} {fmt(100 * f, 0)}%" for v, f in zip(VARIANTS, fracs, strict=False)
            ),
            "",
            verdict(bool(fracs) and min(fracs) > 0.5),
            "over 50% of the units in the first quarter, every method",
        )
    )
    _claim_pair(
        rep,
        "§4 fig. 3",
        "differences in final failures, reward and steer are highly significant (p < 0.001)",
        r,
        METRICS,
        "final",
        0.001,
        "any",
    )


def claims_fig4(rep: PaperReport, r) -> None:
    _claim_pair(
        rep,
        "§4 fig. 4",
        "average reward: continuous better than discrete from the beginning in failures, reward and steer",
        r,
        METRICS,
        "initial",
        0.05,
        "b",
    )
    _claim_pair(
        rep,
        "§4 fig. 4",
        "average reward: continuous better at the end, p < 0.001",
        r,
        METRICS,
        "final",
        0.001,
        "b",
    )


def claims_fig5(rep: PaperReport, r) -> None:
    _claim_pair(
        rep,
        "§4 fig. 5",
        "discrete: average reward beats discounted in failures and reward (final, p < 0.001)",
        r,
        ("failures", "reward"),
        "final",
        0.001,
        "b",
    )
    for group, text, want_flat in (
        (
            rep.vg("discrete", "average"),
            "discrete average-reward steer stays at a constant level",
            True,
        ),
        (
            rep.vg("discrete", "discounted"),
            "discrete discounted steer improves linearly over time",
            False,
        ),
    ):
        c = rep.curves(group, "steer")
        if c.shape[0] < 2:
            continue
        slope, p = st.slope_test(c)
        ok = p >= 0.05 if want_flat else (slope < 0 and p < 0.05)
        crit = (
            "per-run least-squares slope of steer vs episode: mean not different from 0 (p ≥ 0.05; "
            "absence of evidence, not proof)"
            if want_flat
            else "per-run slope of steer vs episode negative, one-sample t-test p < 0.05"
        )
        rep.claims.append(
            Claim("§4 fig. 5", text, f"slope {fmt(slope)}° per episode", fmt_p(p), verdict(ok), crit)
        )
    dd, da = rep.vg("discrete", "discounted"), rep.vg("discrete", "average")
    fa = np.nanmean(rep.curves(da, "failures"), axis=1)
    fd = np.nanmean(rep.curves(dd, "failures"), axis=1)
    c = compare(fa, fd)
    if c:
        rep.claims.append(
            Claim(
                "§1, §5",
                "discrete: average-reward learns faster than discounted",
                f"mean failures per episode over all of learning: average {fmt(np.mean(fa))} vs "
                "discounted "
                f"{fmt(np.mean(fd))}",
                fmt_p(c.welch.p_value),
                verdict(better("failures", c, 0.05)),
                "mean failures over the whole learning curve (area under it) lower, Welch p < 0.05",
            )
        )
    _claim_pair(
        rep,
        "§4 fig. 5/6",
        "discrete: differences in final performance highly significant (p < 0.001; failures, reward, steer)",
        r,
        METRICS,
        "final",
        0.001,
        "any",
    )


def claims_fig7(rep: PaperReport, r) -> None:
    _claim_pair(
        rep,
        "§4 fig. 7, §5",
        "continuous: discounted beats average reward on all criteria at the end (p < 0.001)",
        r,
        METRICS,
        "final",
        0.001,
        "a",
    )
    _claim_pair(
        rep,
        "§4 fig. 7",
        "continuous: average reward does better initially",
        r,
        ("failures", "reward"),
        "initial",
        0.05,
        "b",
    )
    cd, ca = rep.vg("continuous", "discounted"), rep.vg("continuous", "average")
    md = np.nanmean(rep.curves(cd, "reward"), axis=0)
    ma = np.nanmean(rep.curves(ca, "reward"), axis=0)
    k = 3
    smooth = lambda m: np.convolve(m, np.ones(k) / k, mode="valid")  # noqa: E731
    sd, sa = smooth(md), smooth(ma)
    ahead = sd > sa
    cross = next((i for i in range(len(ahead)) if ahead[i:].all()), None)
    steps = (cross + k) * 250 if cross is not None else float("nan")
    rep.claims.append(
        Claim(
            "§4 fig. 7",
            "continuous: discounted exceeds average reward after about 1,000 learning steps",
            f"mean reward of discounted stays above average from step {fmt(steps)} on"
            if cross is not None
            else "the discounted mean reward never stays above the average-reward one",
            "",
            verdict(cross is not None and 250 <= steps <= 2_500),
            f"first step after which the {k}-episode moving mean reward of discounted stays above "
            "average "
            "to the end, within 250-2,500",
        )
    )
