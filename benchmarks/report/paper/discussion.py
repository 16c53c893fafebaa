"""What the measurements suggest about the claims that do not reproduce (computed, never typed)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from benchmarks.report.comparison import per_run
from benchmarks.report.data import METRICS
from benchmarks.report.text import fmt
from benchmarks.suites.paper import VARIANTS

if TYPE_CHECKING:
    from benchmarks.report.paper.core import PaperReport


def discussion_section(rep: PaperReport) -> str:
    """What the measurements suggest about the claims that do not reproduce. Every number and
    every comparison here is computed from the data; the sentences only change with them."""
    ref = rep.reflex_reference()
    finals = {}
    for am, rm in VARIANTS:
        g = rep.vg(am, rm)
        if g in rep.d.groups():
            finals[g] = {
                m: float(np.nanmean(per_run(rep.curves(g, m), "final", rep.window))) for m in METRICS
            }
    if not finals:
        return ""
    lines = ["## What the measurements suggest", ""]
    best_fail = min(v["failures"] for v in finals.values())
    if ref["failures"] < best_fail:
        lines.append(
            f"- In this world the reflex-only robot already fails {fmt(ref['failures'])} times per "
            f"episode in the room, fewer than the best learner's final {fmt(best_fail)}, and earns more "
            "reward "
            f"({fmt(ref['reward'])} vs at most {fmt(max(v['reward'] for v in finals.values()))}). The "
            "paper's reflexes failed 7 times per episode and left room to learn; ours leave almost none, "
            "so every comparison between learners here is among policies that start from near the best "
            "failure rate the task allows and drift away from it while they explore. Comparisons that "
            "the paper found highly significant become small differences in this regime."
        )
    min_steer = min(v["steer"] for v in finals.values())
    if min_steer > ref["steer"]:
        lines.append(
            f"- Every learner ends up steering more than the reflexes ({fmt(min_steer)}° or more per "
            f"episode vs {fmt(ref['steer'])}°). A likely reading: the reward pays only 0.1 for "
            "|steer| ≤ 5° inside the lane against −3 for a failure, so straight driving is a weak signal "
            "next to the failures the learners add while they explore."
        )
    furn = rep.d.summary(rep.g("retrain-furnished"))
    if not furn.empty and "furnished/steps_to_learned" in furn:
        learned = int(np.isfinite(furn["furnished/steps_to_learned"].to_numpy(float)).sum())
        ref_f = rep.reflex_reference("furnished")
        late = float(
            np.nanmean(
                per_run(
                    rep.d.curves(rep.g("retrain-furnished"), "units_created", "furnished", n=rep.n_ep),
                    "final",
                    rep.window,
                )
            )
        )
        lines.append(
            f"- In the furnished room {learned} of {len(furn)} re-trained runs reached the learned "
            f"criterion within the cap; the reflex-only robot fails {fmt(ref_f['failures'])} times per "
            "episode there. "
            f"The map is still growing there ({fmt(late, 1)} new units per episode over episodes "
            f"{rep.n_ep - rep.window + 1}-{rep.n_ep} of re-training, figure 9), each new unit "
            "starting from the reflex, so the policy keeps being rebuilt: the paper's 'learned after "
            "5,000 "
            "steps' "
            "does not happen here."
        )
    degs = rep.d.runs.groupby("group")[["n_units", "mean_degree"]].median()
    if {rep.g("retrain-furnished"), rep.vg("continuous", "discounted")} <= set(degs.index):
        big, small = degs.loc[rep.g("retrain-furnished")], degs.loc[rep.vg("continuous", "discounted")]
        lines.append(
            f"- Neighbours per unit depend on the map's size more than on the method: "
            f"{fmt(small['mean_degree'])} with {fmt(small['n_units'], 0)} units after the room's 10,000 "
            f"steps, {fmt(big['mean_degree'])} with {fmt(big['n_units'], 0)} units after the furnished "
            "room (the paper's 'about 5' may describe larger maps than our 10,000-step room maps)."
        )
    return "\n".join(lines)
