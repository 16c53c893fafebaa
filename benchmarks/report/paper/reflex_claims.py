"""The paper's central claim, first in the claims table: starting from its reflexes, the learner does
better than the reflex-only robot (abstract, sections 1, 2.1 and 4), in each of the four methods."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from benchmarks.report.comparison import Claim, better, compare, per_run
from benchmarks.report.data import METRICS
from benchmarks.report.text import fmt, fmt_p, verdict
from benchmarks.suites.paper import VARIANTS

if TYPE_CHECKING:
    from benchmarks.report.paper.core import PaperReport

ALPHA = 0.01  # the criterion for the failure claim: Welch p < 0.01


def _deployed(rep: PaperReport, group: str, metric: str) -> np.ndarray:
    ev = rep.d.evaluation
    if ev.empty or metric not in ev:
        return np.array([])
    e = ev[ev["group"] == group]
    return e.groupby("run_id")[metric].mean().to_numpy(float) if not e.empty else np.array([])


def claims_vs_reflex(rep: PaperReport) -> list[Claim]:
    """Per criterion (failures, reward, steer), each method's final training performance and its deployed
    one (stock predict loop) against the reflex-only robot's per-run means, Welch p < 0.01."""
    reflex_group = rep.g("reflex-room")
    if reflex_group not in rep.d.groups():
        return []
    out = []
    for metric, text in (
        ("failures", "from its reflexes, the learner ends with fewer failures than the reflex-only robot"),
        ("reward", "from its reflexes, the learner ends with more reward than the reflex-only robot"),
        ("steer", "from its reflexes, the learner ends steering less than the reflex-only robot"),
    ):
        if metric not in METRICS:
            continue
        reflex = per_run(rep.curves(reflex_group, metric), "final", rep.window)
        oks, measured, ps = [], [], []
        for am, rm in VARIANTS:
            g = rep.vg(am, rm)
            if g not in rep.d.groups():
                continue
            for where, sample in (
                ("final", per_run(rep.curves(g, metric), "final", rep.window)),
                ("deployed", _deployed(rep, g, metric)),
            ):
                c = compare(sample, reflex)
                if c is None:
                    continue
                oks.append(better(metric, c, ALPHA))
                measured.append(f"{am}-{rm} {where} {fmt(np.mean(sample))}")
                ps.append(f"{am[:4]}-{rm[:4]} {where} {fmt_p(c.welch.p_value)}")
        if not oks:
            continue
        n_ok = sum(oks)
        out.append(
            Claim(
                "§1, §4",
                text,
                f"reflex {fmt(np.mean(reflex))}; " + "; ".join(measured) + f" ({n_ok} of {len(oks)} better)",
                "; ".join(ps),
                verdict(n_ok == len(oks)),
                f"every method, final training performance (mean of {rep.window} episodes per run) and "
                f"deployed (evaluation episodes, stock predict loop), better than the reflex-only robot's "
                f"final performance, Welch p < {ALPHA} (criterion of issue 10, set before this suite ran)",
            )
        )
    return out
