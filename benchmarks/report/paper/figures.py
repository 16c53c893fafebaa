"""The paper's table 1 (the reflex-only robot), figures 3, 4, 5, 7 (learning curves, per-run comparisons) and
figures 6 and 8 (trajectories)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from benchmarks.report import plots
from benchmarks.report.comparison import Claim, compare, per_run
from benchmarks.report.data import METRICS
from benchmarks.report.paper.claims import claims_fig3, claims_fig4, claims_fig5, claims_fig7
from benchmarks.report.text import fmt, fmt_p, mean_sd, table

if TYPE_CHECKING:
    from benchmarks.report.paper.core import PaperReport


def reflex_table(rep: PaperReport) -> None:
    rows = []
    for group in (rep.g("reflex-room"), rep.g("reflex-furnished")):
        if group not in rep.d.groups():
            continue
        ep = rep.d.episodes[rep.d.episodes["group"] == group]
        cells = [mean_sd(ep[m].to_numpy()) for m in (*METRICS, "collisions")]
        rows.append([f"{group} ({ep['run_id'].nunique()} runs, {len(ep)} episodes)", *cells])
    rows.append(["the paper's simulator (section 4)", "7", "-11.5", "1220", "none reported"])
    rep.sections.append(
        "## The reflex-only robot (section 4)\n\nPer 250-step episode, mean ± sd over all episodes of "
        "all runs (the reflexes do not learn; each run is a different start).\n\n"
        + table(["", "failures", "reward", "steer [deg]", "collisions"], rows)
    )
    if rep.g("reflex-room") in rep.d.groups():
        ref = rep.reflex_reference()
        rep.claims.append(
            Claim(
                "§4",
                "reflex-only robot: 7 failures, -11.5 reward, 1220° steer per episode",
                f"{fmt(ref['failures'])} failures, {fmt(ref['reward'])} reward, {fmt(ref['steer'])}° steer",
                "",
                "different world: reference only",
                "our simulator is not the paper's (the world was not tuned to these numbers)",
            )
        )


def figure(
    rep: PaperReport, number: int, title: str, a: tuple[str, str], b: tuple[str, str]
) -> dict[str, Any]:
    ga, gb = rep.vg(*a), rep.vg(*b)
    if not {ga, gb} <= rep.d.groups():
        return {}
    name_a, name_b = f"(1) {a[0]}, {a[1]}", f"(2) {b[0]}, {b[1]}"
    curves = {name_a: {}, name_b: {}}
    for metric, _ in plots.PANELS:
        curves[name_a][metric] = rep.curves(ga, metric)
        curves[name_b][metric] = rep.curves(gb, metric)
    png = rep.d.out / f"figure{number}{rep.suffix}.png"
    plots.four_panel(curves, png, f"Figure {number}: {title}", reference=rep.reflex_reference())
    results: dict[str, Any] = {}
    rows = []
    for metric in (*METRICS, "units_created"):
        for where in ("initial", "final"):
            ca = per_run(curves[name_a][metric], where, rep.window)
            cb = per_run(curves[name_b][metric], where, rep.window)
            c = compare(ca, cb)
            results[(metric, where)] = c
            if c is None:
                continue
            rows.append(
                [
                    metric,
                    where,
                    mean_sd(ca),
                    mean_sd(cb),
                    fmt(c.diff),
                    fmt_p(c.welch.p_value),
                    fmt_p(c.student.p_value),
                ]
            )
    ep_lo, ep_hi = rep.n_ep - rep.window + 1, rep.n_ep
    rep.sections.append(
        f"## Figure {number}: {title}\n\n![figure {number}]({png.name})\n\n"
        f"Initial = mean over episodes 1-{rep.window}, final = episodes {ep_lo}-{ep_hi}, per run; "
        f"mean ± sd over runs; difference (1) − (2); two-sided p-values.\n\n"
        + table(["metric", "window", name_a, name_b, "(1) − (2)", "p (Welch)", "p (Student)"], rows)
    )
    return results


def figures(rep: PaperReport) -> None:
    dd, cd = ("discrete", "discounted"), ("continuous", "discounted")
    da, ca = ("discrete", "average"), ("continuous", "average")
    r3 = figure(rep, 3, "discounted reward, discrete vs continuous action", dd, cd)
    r4 = figure(rep, 4, "average reward, discrete vs continuous action", da, ca)
    r5 = figure(rep, 5, "discrete action, discounted vs average reward", dd, da)
    r7 = figure(rep, 7, "continuous action, discounted vs average reward", cd, ca)
    if r3:
        claims_fig3(rep, r3)
    if r4:
        claims_fig4(rep, r4)
    if r5:
        claims_fig5(rep, r5)
    if r7:
        claims_fig7(rep, r7)


def trajectories(rep: PaperReport) -> None:
    tr = rep.d.trajectories
    items = [
        (
            6,
            "a",
            rep.vg("discrete", "average"),
            "room",
            "WallFollowing-v1",
            "discrete average-reward, last training episode",
        ),
        (
            6,
            "b",
            rep.vg("discrete", "discounted"),
            "room",
            "WallFollowing-v1",
            "discrete discounted, last training episode",
        ),
        (
            8,
            "",
            rep.g("retrain-furnished"),
            "furnished",
            "WallFollowingFurnished-v1",
            "continuous discounted in the furnished room, last episode of re-training",
        ),
    ]
    lines = []
    for number, panel, group, _phase, env_id, caption in items:
        run = rep.d.summary(group)
        if run.empty:
            continue
        run_id = run.iloc[0]["run_id"]  # the lowest seed: not picked by its result
        rows = tr[tr["run_id"] == run_id]
        xy = rows[["x", "y"]].to_numpy(float)
        if xy.size == 0:
            continue
        # the failure steps' poses (where the robot backed off to); results saved before the column: none
        failed = rows["failure"].fillna(0).to_numpy(bool) if "failure" in rows else None
        png = rep.d.out / f"figure{number}{panel}{rep.suffix}.png"
        ep = rep.d.episodes[rep.d.episodes["run_id"] == run_id]
        last = ep.iloc[-1]
        title = (
            f"Figure {number}{panel}: {caption}\n{run_id}: {int(last['failures'])} failures"
            f"{'' if failed is not None else ' (their points not recorded)'}, "
            f"reward {fmt(last['reward'])}, steer {fmt(last['steer'])}°"
        )
        try:
            plots.trajectory(env_id, [xy], png, title, None if failed is None else xy[failed])
        except Exception as exc:  # the drawing needs the render extra; say so instead of failing
            lines.append(f"(figure {number}{panel} not drawn: {type(exc).__name__}: {exc})")
            continue
        lines.append(f"![figure {number}{panel}]({png.name})")
    if lines:
        rep.sections.append(
            "## Figures 6 and 8: trajectories\n\nThe last training episode of the lowest-seed run of "
            "each "
            "method (not chosen by its result); the robot is drawn at the env's reset pose.\n\n"
            + "\n\n".join(lines)
        )
