"""Figure 9 and the shaping claims: re-training in the furnished room after the room, against learning it
from scratch."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from benchmarks.report import plots
from benchmarks.report.comparison import Claim, better, compare, per_run
from benchmarks.report.text import fmt, fmt_p, mean_sd, table, verdict

if TYPE_CHECKING:
    from benchmarks.report.paper.core import PaperReport


def retraining(rep: PaperReport) -> None:
    if rep.g("retrain-furnished") not in rep.d.groups():
        return
    g = rep.g("retrain-furnished")
    curves = {"(1) re-training after the room": {}, "(2) from scratch": {}}
    for metric, _ in plots.PANELS:
        curves["(1) re-training after the room"][metric] = rep.d.curves(g, metric, "furnished", n=rep.n_ep)
        curves["(2) from scratch"][metric] = rep.d.curves(
            rep.g("scratch-furnished"), metric, "furnished", n=rep.n_ep
        )
    png = rep.d.out / f"figure9{rep.suffix}.png"
    plots.four_panel(
        curves,
        png,
        "Figure 9: continuous discounted CAQ in the furnished room",
        reference=rep.reflex_reference("furnished"),
        reference_label="reflex only (furnished)",
    )
    re = curves["(1) re-training after the room"]

    room_units = rep.d.curves(g, "units_created", "room", n=rep.n_ep)
    units_room = np.nansum(room_units, axis=1)
    units_furn = np.nansum(re["units_created"], axis=1)
    s = rep.d.summary(g)
    s0 = rep.d.summary(rep.g("scratch-furnished"))
    after = s["furnished/steps_to_learned"].to_numpy(float)
    scratch = s0["furnished/steps_to_learned"].to_numpy(float) if not s0.empty else np.array([])
    room_steps = float(s["room/steps"].iloc[0]) if "room/steps" in s else float("nan")
    cap = _cap(rep)
    rows = [
        ["units created in the room (first phase)", mean_sd(units_room)],
        [f"units created in the furnished room, first {rep.n_ep} episodes", mean_sd(units_furn)],
        [
            "steps to learned in the furnished room after the room (re-training)",
            _censored(after, cap),
        ],
        ["same, counting the room's steps too", _censored(after + room_steps, cap + room_steps)],
        ["steps to learned in the furnished room from scratch", _censored(scratch, cap)],
    ]
    rep.sections.append(
        "## Figure 9 and the shaping effect\n\n"
        f"Re-training: continuous discounted CAQ learns {fmt(room_steps)} steps in the room, then goes "
        "on "
        "learning in the furnished room with the same map (the paper's figure 9 shows this phase). From "
        "scratch: the same learner in the furnished room only. Both furnished phases run at least "
        f"{rep.n_ep * 250:,} steps and on until *learned* (at most 1 failure per episode over 5 "
        f"consecutive episodes), capped at {fmt(cap)} steps.\n\n![figure 9]({png.name})\n\n"
        + table(["quantity", "value"], rows)
    )
    fi = per_run(re["failures"], "initial", rep.window)
    ff = per_run(re["failures"], "final", rep.window)
    c = compare(ff, fi)
    if c:
        rep.claims.append(
            Claim(
                "§4 fig. 9",
                "the room's strategies are not fully satisfactory in the furnished room, but "
                "performance improves quite rapidly",
                f"failures first {rep.window} episodes {fmt(np.mean(fi))} → last {rep.window} "
                f"{fmt(np.mean(ff))}",
                fmt_p(c.welch.p_value),
                verdict(better("failures", c, 0.05)),
                "final failures below initial failures, Welch p < 0.05",
            )
        )
    ratio = float(np.mean(units_furn) / np.mean(units_room)) if np.mean(units_room) > 0 else float("nan")
    rep.claims.append(
        Claim(
            "§4 fig. 8-9",
            "during re-training the robot adds only a few more units",
            f"{fmt(np.mean(units_furn), 1)} new units in the furnished room vs "
            f"{fmt(np.mean(units_room), 1)} "
            f"in the room (ratio {fmt(ratio)})",
            "",
            verdict(ratio < 0.25),
            "units created in the furnished phase (same number of episodes) under 25% of the room's",
        )
    )
    med_after = float(np.nanmedian(np.where(np.isfinite(after), after, np.inf))) if after.size else np.nan
    rep.claims.append(
        Claim(
            "§4 fig. 9",
            "re-training: appropriate reactive rules learned after 5,000 steps",
            f"median steps to learned {fmt(med_after)} ({int(np.isfinite(after).sum())}/{after.size} "
            "runs learned)",
            "",
            verdict(np.isfinite(med_after) and med_after <= 5_000),
            "median steps to *learned* in the furnished phase ≤ 5,000",
        )
    )
    if scratch.size:
        med_s = float(np.nanmedian(np.where(np.isfinite(scratch), scratch, np.inf)))
        rep.claims.append(
            Claim(
                "§4",
                "from scratch the furnished room needs about 25,000 learning steps",
                f"median {fmt(med_s)} ({int(np.isfinite(scratch).sum())}/{scratch.size} runs learned "
                "within "
                f"{fmt(cap)})",
                "",
                verdict(np.isfinite(med_s) and 12_500 <= med_s <= 50_000),
                "median steps to learned within a factor 2 of 25,000",
            )
        )
        tot = after + room_steps
        med_t = float(np.nanmedian(np.where(np.isfinite(tot), tot, np.inf)))
        rep.claims.append(
            Claim(
                "§4",
                "after the room it takes about 15,000 learning steps (the room's 10,000 included)",
                f"median {fmt(med_t)} total",
                "",
                verdict(np.isfinite(med_t) and 7_500 <= med_t <= 30_000),
                "median total steps to learned within a factor 2 of 15,000",
            )
        )
        a_c = np.where(np.isfinite(tot), tot, cap + room_steps)
        s_c = np.where(np.isfinite(scratch), scratch, cap)
        cs = compare(a_c, s_c)
        rep.claims.append(
            Claim(
                "§4",
                "shaping: learning the room first takes fewer total steps than learning the furnished "
                "room from scratch",
                f"total {fmt(np.mean(a_c))} vs scratch {fmt(np.mean(s_c))} (mean, unlearned runs at the cap)",
                "n/a: no run learned in either arm"
                if not (np.isfinite(tot).any() or np.isfinite(scratch).any())
                else (fmt_p(cs.welch.p_value) if cs else "n/a"),
                verdict(bool(cs) and better("steps_to_learned", cs, 0.05)),
                "mean total steps (censored at the cap) lower, Welch p < 0.05",
            )
        )


def _cap(rep: PaperReport) -> float:
    for spec in rep.d.specs:
        if spec["group"] == rep.g("scratch-furnished"):
            return float(spec["phases"][0]["steps"])
    return float("nan")


def _censored(x: np.ndarray, cap: float) -> str:
    if x.size == 0:
        return "n/a"
    learned = np.isfinite(x)
    med = np.nanmedian(np.where(learned, x, np.inf))
    mean = np.mean(x[learned]) if learned.any() else float("nan")
    return (
        f"median {fmt(float(med))}, mean of learned runs {fmt(mean)}; "
        f"{int(learned.sum())}/{x.size} runs learned within {fmt(cap)}"
    )
