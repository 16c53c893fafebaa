"""Collisions at every stage, the map at the end of learning, and the deterministic evaluation."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from benchmarks.report.comparison import Claim
from benchmarks.report.data import METRICS
from benchmarks.report.text import fmt, fmt_p, mean_sd, p_text, table, verdict
from benchmarks.suites.paper import VARIANTS

if TYPE_CHECKING:
    from benchmarks.report.paper.core import PaperReport


def safety_and_map(rep: PaperReport) -> None:
    ep = rep.d.episodes[rep.d.episodes["group"].isin(rep.paper_groups())]
    rows = []
    total = 0
    for (group, phase), part in ep.groupby(["group", "phase"], sort=True):
        n = int(part["collisions"].sum())
        if not str(group).startswith("reflex"):
            total += n
        rows.append([group, phase, str(len(part)), str(n), str(int(part["collisions"].max()))])
    ev = rep.d.evaluation[rep.d.evaluation["group"].isin(rep.paper_groups())]
    ev_total = int(ev["collisions"].sum()) if not ev.empty else 0
    rep.sections.append(
        "## Collisions at every stage\n\n"
        + table(["experiment", "phase", "episodes", "collisions", "max in one episode"], rows)
        + f"\n\nDeterministic evaluation episodes after learning: {ev_total} collisions in {len(ev)} "
        "episodes."
    )
    rep.claims.append(
        Claim(
            "§4",
            "none of the robots collide at any stage of learning",
            f"{total} collisions in {int((~ep['group'].astype(str).str.startswith('reflex')).sum())} "
            "CAQ learning "
            f"episodes; {ev_total} in evaluation",
            "",
            verdict(total == 0 and ev_total == 0),
            "zero collisions in every learning and evaluation episode of every learner",
        )
    )
    rows, degs = [], []
    for am, rm in VARIANTS:
        s = rep.d.summary(rep.vg(am, rm))
        if s.empty:
            continue
        degs.append(s["mean_degree"].to_numpy(float))
        rows.append(
            [
                rep.vg(am, rm),
                mean_sd(s["n_units"].to_numpy(float)),
                mean_sd(s["mean_degree"].to_numpy(float)),
            ]
        )
    if degs:
        from scipy import stats as sps

        p = float(sps.f_oneway(*degs).pvalue) if len(degs) > 1 and all(d.size > 1 for d in degs) else np.nan
        means = [float(np.mean(d)) for d in degs]
        rep.sections.append(
            "## The map at the end of learning\n\nUnits, and neighbours per unit (2 × edges / units), "
            f"after {rep.n_ep * 250:,} steps, mean ± sd over runs.\n\n"
            + table(["method", "units", "neighbours per unit"], rows)
            + f"\n\nOne-way ANOVA of neighbours per unit across methods: p {p_text(p)}."
        )
        rep.claims.append(
            Claim(
                "§2.2",
                "on average every unit is connected to about 5 others at the end, the same for every method",
                ", ".join(f"{r[0][4:]} {fmt(m)}" for r, m in zip(rows, means, strict=True)),
                fmt_p(p),
                verdict(all(4.0 <= m <= 6.0 for m in means) and (max(means) - min(means)) <= 1.0),
                "every method's mean neighbours per unit in [4, 6] and within 1 of each other (ANOVA p "
                "shown)",
            )
        )


def evaluation(rep: PaperReport) -> None:
    ev = rep.d.evaluation
    if ev.empty:
        return
    rows = []
    for am, rm in VARIANTS:
        g = rep.vg(am, rm)
        e = ev[ev["group"] == g]
        if e.empty:
            continue
        per = e.groupby("run_id")[list(METRICS)].mean()
        rows.append([g, *[mean_sd(per[m].to_numpy()) for m in METRICS]])
    for g in (rep.g("retrain-furnished"), rep.g("scratch-furnished")):
        e = ev[ev["group"] == g]
        if not e.empty:
            per = e.groupby("run_id")[list(METRICS)].mean()
            rows.append([g, *[mean_sd(per[m].to_numpy()) for m in METRICS]])
    n_eval = int(ev.groupby("run_id").size().max())
    rep.sections.append(
        "## Deterministic evaluation after learning\n\n"
        f"{n_eval} episodes per run on evaluation seeds never used in training, "
        "`model.predict(obs, deterministic=True)`; per-run means, then mean ± sd over runs.\n\n"
        + table(["method", "failures", "reward", "steer [deg]"], rows)
    )
    s = rep.d.runs[(rep.d.runs["algo"] == "caq") & rep.d.runs["group"].isin(rep.paper_groups())]
    if "room/steps_per_second" in s:
        sps_ = s["room/steps_per_second"].to_numpy(float)
        rep.claims.append(
            Claim(
                "§5",
                "efficient: allows real-time robot control and learning",
                f"learn() at {fmt(float(np.nanmedian(sps_)), 0)} steps/s (median over runs, env "
                "included) vs "
                "2 steps/s for a 0.5 s control period",
                "",
                verdict(float(np.nanmedian(sps_)) > 2.0),
                "learning throughput above the robot's control rate",
            )
        )
