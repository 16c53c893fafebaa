"""Build the plots, the Markdown report and the README summary of a suite from its raw CSVs.

    python -m benchmarks.report benchmarks/results/paper

Reads only what :mod:`benchmarks.suite` wrote (``runs.csv``, ``episodes/*.csv``, ``evaluation.csv``,
``trajectories.csv``, ``meta.json``, ``specs.json``), so a report can be rebuilt without re-running.

Definitions used throughout (stated again at the top of every report):

- *final performance* of a run: its mean over the last ``WINDOW`` (5) training episodes of the paper's
  40 (episodes 36-40); *initial performance*: the mean over its first ``WINDOW`` episodes;
- *learned*: at most 1 failure per episode over 5 consecutive episodes (:func:`stats.steps_to_learned`);
- p-values are two-sided; "significant" means p < 0.001 where the paper claims "p < 0.001", else 0.05.
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from benchmarks import plots
from benchmarks import stats as st
from benchmarks.suite import VARIANTS, variant_group

WINDOW = 5
METRICS = ("failures", "reward", "steer")
LOWER_IS_BETTER = {
    "failures": True,
    "reward": False,
    "steer": True,
    "collisions": True,
    "cum_failures": True,
    "cum_collisions": True,
    "steps_to_learned": True,
}
#: The paper's reflex-only robot (section 4), per 250-step episode.
PAPER_REFLEX = {"failures": 7.0, "reward": -11.5, "steer": 1220.0}
#: The baselines suite's groups, in the report's order (a group is one algorithm with one setting).
BASELINE_GROUPS = ("caq", "caq-tuned", "dqn", "ppo", "sac", "residual-sac", "reflex")
#: CAQ's groups there, each compared with every other group.
CAQ_GROUPS = {"caq": "CAQ", "caq-tuned": "CAQ tuned"}
#: The learners CAQ is measured against (the moonshot's "best baseline" is one of them).
PEER_GROUPS = ("dqn", "ppo", "sac", "residual-sac")


# --------------------------------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------------------------------


@dataclass
class Data:
    out: Path
    runs: pd.DataFrame
    episodes: pd.DataFrame
    evaluation: pd.DataFrame
    trajectories: pd.DataFrame
    meta: dict[str, Any]
    specs: list[dict[str, Any]]

    def groups(self) -> set[str]:
        return set(self.runs["group"])

    def curves(
        self,
        group: str,
        metric: str,
        phase: str | None = None,
        budget: str | None = None,
        n: int | None = None,
    ) -> np.ndarray:
        """(runs, episodes) array of ``metric`` for ``group`` (seed order), NaN-padded."""
        ep = self.episodes[self.episodes["group"] == group]
        if phase is not None:
            ep = ep[ep["phase"] == phase]
        if budget is not None:
            ep = ep[ep["budget"].fillna("") == budget]
        if ep.empty:
            return np.empty((0, 0))
        table = ep.pivot_table(index="seed", columns="episode", values=metric, aggfunc="first")
        arr = table.sort_index().to_numpy(dtype=float)
        return arr[:, :n] if n is not None else arr

    def summary(self, group: str, budget: str | None = None) -> pd.DataFrame:
        r = self.runs[self.runs["group"] == group]
        if budget is not None:
            r = r[r["budget"].fillna("") == budget]
        return r.sort_values("seed")


def load(out: Path) -> Data:
    out = Path(out)
    runs = pd.read_csv(out / "runs.csv", dtype={"budget": str})
    runs["budget"] = runs["budget"].fillna("")
    frames = [pd.read_csv(p) for p in sorted((out / "episodes").glob("*.csv"))]
    frames = [f for f in frames if not f.empty]
    episodes = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=["run_id"])
    episodes = episodes.merge(runs[["run_id", "group", "budget", "seed", "algo"]], on="run_id", how="left")
    evaluation = pd.read_csv(out / "evaluation.csv").merge(
        runs[["run_id", "group", "budget", "seed", "algo"]], on="run_id", how="left"
    )
    trajectories = pd.read_csv(out / "trajectories.csv")
    meta = json.loads((out / "meta.json").read_text())
    specs = json.loads((out / "specs.json").read_text())
    return Data(out, runs, episodes, evaluation, trajectories, meta, specs)


# --------------------------------------------------------------------------------------------------
# Formatting
# --------------------------------------------------------------------------------------------------


def fmt(x: float, digits: int = 2) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    if abs(x) >= 1000:
        return f"{x:,.0f}"
    return f"{x:.{digits}f}"


def fmt_p(p: float) -> str:
    if p is None or not np.isfinite(p):
        return "n/a"
    return "< 1e-4" if p < 1e-4 else f"{p:.4f}"


def p_text(p: float) -> str:
    """'= 0.0123' or '< 1e-4', to follow a 'p'."""
    text = fmt_p(p)
    return text if text.startswith("<") else f"= {text}"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def mean_sd(x: np.ndarray) -> str:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return "n/a"
    sd = x.std(ddof=1) if x.size > 1 else 0.0
    return f"{fmt(x.mean())} ± {fmt(sd)}"


# --------------------------------------------------------------------------------------------------
# The paper (section 4)
# --------------------------------------------------------------------------------------------------


def per_run(curves: np.ndarray, where: str, window: int = WINDOW) -> np.ndarray:
    """Per-run mean over the first (``initial``) or last (``final``) ``window`` episodes."""
    if curves.size == 0:
        return np.array([])
    part = curves[:, :window] if where == "initial" else curves[:, -window:]
    return np.nanmean(part, axis=1)


@dataclass
class Comparison:
    a: np.ndarray
    b: np.ndarray
    welch: st.TTest
    student: st.TTest

    @property
    def diff(self) -> float:
        return float(np.mean(self.a) - np.mean(self.b))


def compare(a: np.ndarray, b: np.ndarray) -> Comparison | None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2 or b.size < 2:
        return None
    return Comparison(a, b, st.welch_t(a, b), st.student_t(a, b))


@dataclass
class Claim:
    source: str
    claim: str
    measured: str
    p: str
    holds: str
    criterion: str


def better(metric: str, c: Comparison, alpha: float) -> bool:
    """Is sample a better than sample b in ``metric``, significantly (Welch) at ``alpha``?"""
    direction = c.diff < 0 if LOWER_IS_BETTER[metric] else c.diff > 0
    return bool(direction and c.welch.p_value < alpha)


def verdict(ok: bool) -> str:
    return "holds" if ok else "does not hold"


class PaperReport:
    """Figures 3-9, Table-1 reflex baseline, collisions, neighbours, units, and the claims table."""

    def __init__(self, data: Data, suffix: str = "", label: str = "") -> None:
        """``suffix``: the groups' suffix (``"-safe"``: the same experiments with the safe reflex), also
        appended to the figures' file names; ``label``: appended to the section headings."""
        self.d = data
        self.suffix = suffix
        self.label = label
        self.n_ep = self._n_episodes()
        self.window = max(1, min(WINDOW, self.n_ep // 4 or 1))
        self.claims: list[Claim] = []
        self.sections: list[str] = []

    def g(self, group: str) -> str:
        """The name of one of the paper's groups in this report's column (paper or safe reflex)."""
        return group + self.suffix

    def vg(self, action_mode: str, reward_mode: str) -> str:
        return self.g(variant_group(action_mode, reward_mode))

    def _n_episodes(self) -> int:
        c = self.d.curves(self.vg("continuous", "discounted"), "failures", phase="room")
        return int(c.shape[1]) if c.size else 0

    def paper_groups(self) -> list[str]:
        return [
            *(self.vg(*v) for v in VARIANTS),
            self.g("retrain-furnished"),
            self.g("scratch-furnished"),
            self.g("reflex-room"),
            self.g("reflex-furnished"),
        ]

    def curves(self, group: str, metric: str, phase: str = "room") -> np.ndarray:
        return self.d.curves(group, metric, phase=phase, n=self.n_ep)

    def reflex_reference(self, phase: str = "room") -> dict[str, float]:
        group = self.g("reflex-room") if phase == "room" else self.g("reflex-furnished")
        return {m: float(np.nanmean(self.d.curves(group, m, phase=phase))) for m in METRICS}

    # ---- Table 1 reflex-only robot ----
    def reflex(self) -> None:
        rows = []
        for group in (self.g("reflex-room"), self.g("reflex-furnished")):
            if group not in self.d.groups():
                continue
            ep = self.d.episodes[self.d.episodes["group"] == group]
            cells = [mean_sd(ep[m].to_numpy()) for m in (*METRICS, "collisions")]
            rows.append([f"{group} ({ep['run_id'].nunique()} runs, {len(ep)} episodes)", *cells])
        rows.append(["the paper's simulator (section 4)", "7", "-11.5", "1220", "none reported"])
        self.sections.append(
            "## The reflex-only robot (section 4)\n\nPer 250-step episode, mean ± sd over all episodes of "
            "all runs (the reflexes do not learn; each run is a different start).\n\n"
            + table(["", "failures", "reward", "steer [deg]", "collisions"], rows)
        )
        if self.g("reflex-room") in self.d.groups():
            ref = self.reflex_reference()
            self.claims.append(
                Claim(
                    "§4",
                    "reflex-only robot: 7 failures, -11.5 reward, 1220° steer per episode",
                    f"{fmt(ref['failures'])} failures, {fmt(ref['reward'])} reward, {fmt(ref['steer'])}° "
                    "steer",
                    "",
                    "different world: reference only",
                    "our simulator is not the paper's (the world was not tuned to these numbers)",
                )
            )

    # ---- figures 3, 4, 5, 7 ----
    def figure(self, number: int, title: str, a: tuple[str, str], b: tuple[str, str]) -> dict[str, Any]:
        ga, gb = self.vg(*a), self.vg(*b)
        if not {ga, gb} <= self.d.groups():
            return {}
        name_a, name_b = f"(1) {a[0]}, {a[1]}", f"(2) {b[0]}, {b[1]}"
        curves = {name_a: {}, name_b: {}}
        for metric, _ in plots.PANELS:
            curves[name_a][metric] = self.curves(ga, metric)
            curves[name_b][metric] = self.curves(gb, metric)
        png = self.d.out / f"figure{number}{self.suffix}.png"
        plots.four_panel(curves, png, f"Figure {number}: {title}", reference=self.reflex_reference())
        results: dict[str, Any] = {}
        rows = []
        for metric in (*METRICS, "units_created"):
            for where in ("initial", "final"):
                ca = per_run(curves[name_a][metric], where, self.window)
                cb = per_run(curves[name_b][metric], where, self.window)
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
        ep_lo, ep_hi = self.n_ep - self.window + 1, self.n_ep
        self.sections.append(
            f"## Figure {number}: {title}\n\n![figure {number}]({png.name})\n\n"
            f"Initial = mean over episodes 1-{self.window}, final = episodes {ep_lo}-{ep_hi}, per run; "
            f"mean ± sd over runs; difference (1) − (2); two-sided p-values.\n\n"
            + table(["metric", "window", name_a, name_b, "(1) − (2)", "p (Welch)", "p (Student)"], rows)
        )
        return results

    def figures(self) -> None:
        dd, cd = ("discrete", "discounted"), ("continuous", "discounted")
        da, ca = ("discrete", "average"), ("continuous", "average")
        r3 = self.figure(3, "discounted reward, discrete vs continuous action", dd, cd)
        r4 = self.figure(4, "average reward, discrete vs continuous action", da, ca)
        r5 = self.figure(5, "discrete action, discounted vs average reward", dd, da)
        r7 = self.figure(7, "continuous action, discounted vs average reward", cd, ca)
        if r3:
            self._claims_fig3(r3)
        if r4:
            self._claims_fig4(r4)
        if r5:
            self._claims_fig5(r5)
        if r7:
            self._claims_fig7(r7)

    def _b_better(self, res, metric, where, alpha) -> tuple[bool, Comparison]:
        """(2) better than (1)? (the figures number the paper's favourite second, except figure 5/7)"""
        c = res[(metric, where)]
        flipped = Comparison(c.b, c.a, st.welch_t(c.b, c.a), st.student_t(c.b, c.a))
        return better(metric, flipped, alpha), flipped

    def _a_better(self, res, metric, where, alpha) -> tuple[bool, Comparison]:
        c = res[(metric, where)]
        return better(metric, c, alpha), c

    def _claim_pair(self, src, text, res, metrics, where, alpha, which) -> None:
        oks, meas, ps = [], [], []
        for m in metrics:
            ok, c = (self._b_better if which == "b" else self._a_better)(res, m, where, alpha)
            if which == "any":  # a significant difference, whichever way
                ok = c.welch.p_value < alpha
            oks.append(ok)
            meas.append(f"{m}: {fmt(np.mean(c.a))} vs {fmt(np.mean(c.b))}")
            ps.append(f"{m} {fmt_p(c.welch.p_value)}")
        crit = f"{where} performance (mean of {self.window} episodes per run), Welch p < {alpha}" + (
            "" if which == "any" else ", in the claimed direction"
        )
        self.claims.append(Claim(src, text, "; ".join(meas), "; ".join(ps), verdict(all(oks)), crit))

    def _claims_fig3(self, r) -> None:
        self._claim_pair(
            "§4 fig. 3",
            "discounted: continuous beats discrete in failures and reward at the end",
            r,
            ("failures", "reward"),
            "final",
            0.001,
            "b",
        )
        self._claim_pair(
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
        self.claims.append(
            Claim(
                "§4 fig. 3",
                "continuous steers slightly over 1° more per step than discrete (discounted)",
                f"{fmt(per_step, 3)}° per step more (final)",
                fmt_p(c.welch.p_value),
                verdict(1.0 <= per_step <= 2.0 and c.welch.p_value < 0.05),
                "final steer difference per step in [1, 2]°, Welch p < 0.05",
            )
        )
        ua = self.d.summary(self.vg("discrete", "discounted"))["n_units"].to_numpy(float)
        ub = self.d.summary(self.vg("continuous", "discounted"))["n_units"].to_numpy(float)
        cu = compare(ua, ub)
        ratio = float(np.mean(ua) / np.mean(ub)) if np.mean(ub) > 0 else float("nan")
        self.claims.append(
            Claim(
                "§4 fig. 3",
                "both discounted methods create approximately the same number of units",
                f"discrete {fmt(np.mean(ua), 1)} vs continuous {fmt(np.mean(ub), 1)} units (ratio "
                f"{fmt(ratio)})",
                fmt_p(cu.welch.p_value) if cu else "n/a",
                verdict(0.8 <= ratio <= 1.25),
                "ratio of mean units at the end in [0.8, 1.25]",
            )
        )
        self.claims.append(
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
            u = self.curves(self.vg(am, rm), "units_created")
            if u.size:
                quarter = max(1, u.shape[1] // 4)
                fracs.append(float(np.nansum(u[:, :quarter]) / max(np.nansum(u), 1e-12)))
        self.claims.append(
            Claim(
                "§4 fig. 3",
                "most units are added at the early stages of learning",
                "share of units created in the first quarter of learning: "
                + ", ".join(
                    f"{variant_group(*v)[4:]} {fmt(100 * f, 0)}%"
                    for v, f in zip(VARIANTS, fracs, strict=False)
                ),
                "",
                verdict(bool(fracs) and min(fracs) > 0.5),
                "over 50% of the units in the first quarter, every method",
            )
        )
        self._claim_pair(
            "§4 fig. 3",
            "differences in final failures, reward and steer are highly significant (p < 0.001)",
            r,
            METRICS,
            "final",
            0.001,
            "any",
        )

    def _claims_fig4(self, r) -> None:
        self._claim_pair(
            "§4 fig. 4",
            "average reward: continuous better than discrete from the beginning "
            "in failures, reward and steer",
            r,
            METRICS,
            "initial",
            0.05,
            "b",
        )
        self._claim_pair(
            "§4 fig. 4",
            "average reward: continuous better at the end, p < 0.001",
            r,
            METRICS,
            "final",
            0.001,
            "b",
        )

    def _claims_fig5(self, r) -> None:
        self._claim_pair(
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
                self.vg("discrete", "average"),
                "discrete average-reward steer stays at a constant level",
                True,
            ),
            (
                self.vg("discrete", "discounted"),
                "discrete discounted steer improves linearly over time",
                False,
            ),
        ):
            c = self.curves(group, "steer")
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
            self.claims.append(
                Claim("§4 fig. 5", text, f"slope {fmt(slope)}° per episode", fmt_p(p), verdict(ok), crit)
            )
        dd, da = self.vg("discrete", "discounted"), self.vg("discrete", "average")
        fa = np.nanmean(self.curves(da, "failures"), axis=1)
        fd = np.nanmean(self.curves(dd, "failures"), axis=1)
        c = compare(fa, fd)
        if c:
            self.claims.append(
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
        self._claim_pair(
            "§4 fig. 5/6",
            "discrete: differences in final performance highly significant "
            "(p < 0.001; failures, reward, steer)",
            r,
            METRICS,
            "final",
            0.001,
            "any",
        )

    def _claims_fig7(self, r) -> None:
        self._claim_pair(
            "§4 fig. 7, §5",
            "continuous: discounted beats average reward on all criteria at the end (p < 0.001)",
            r,
            METRICS,
            "final",
            0.001,
            "a",
        )
        self._claim_pair(
            "§4 fig. 7",
            "continuous: average reward does better initially",
            r,
            ("failures", "reward"),
            "initial",
            0.05,
            "b",
        )
        cd, ca = self.vg("continuous", "discounted"), self.vg("continuous", "average")
        md = np.nanmean(self.curves(cd, "reward"), axis=0)
        ma = np.nanmean(self.curves(ca, "reward"), axis=0)
        k = 3
        smooth = lambda m: np.convolve(m, np.ones(k) / k, mode="valid")  # noqa: E731
        sd, sa = smooth(md), smooth(ma)
        ahead = sd > sa
        cross = next((i for i in range(len(ahead)) if ahead[i:].all()), None)
        steps = (cross + k) * 250 if cross is not None else float("nan")
        self.claims.append(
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

    # ---- figure 6 and 8 trajectories ----
    def trajectories(self) -> None:
        tr = self.d.trajectories
        items = [
            (
                6,
                "a",
                self.vg("discrete", "average"),
                "room",
                "WallFollowing-v1",
                "discrete average-reward, last training episode",
            ),
            (
                6,
                "b",
                self.vg("discrete", "discounted"),
                "room",
                "WallFollowing-v1",
                "discrete discounted, last training episode",
            ),
            (
                8,
                "",
                self.g("retrain-furnished"),
                "furnished",
                "WallFollowingFurnished-v1",
                "continuous discounted in the furnished room, last episode of re-training",
            ),
        ]
        lines = []
        for number, panel, group, _phase, env_id, caption in items:
            run = self.d.summary(group)
            if run.empty:
                continue
            run_id = run.iloc[0]["run_id"]  # the lowest seed: not picked by its result
            xy = tr[tr["run_id"] == run_id][["x", "y"]].to_numpy(float)
            if xy.size == 0:
                continue
            png = self.d.out / f"figure{number}{panel}{self.suffix}.png"
            ep = self.d.episodes[self.d.episodes["run_id"] == run_id]
            last = ep.iloc[-1]
            title = (
                f"Figure {number}{panel}: {caption}\n{run_id}: {int(last['failures'])} failures, "
                f"reward {fmt(last['reward'])}, steer {fmt(last['steer'])}°"
            )
            try:
                plots.trajectory(env_id, [xy], png, title)
            except Exception as exc:  # the drawing needs the render extra; say so instead of failing
                lines.append(f"(figure {number}{panel} not drawn: {type(exc).__name__}: {exc})")
                continue
            lines.append(f"![figure {number}{panel}]({png.name})")
        if lines:
            self.sections.append(
                "## Figures 6 and 8: trajectories\n\nThe last training episode of the lowest-seed run of "
                "each "
                "method (not chosen by its result); the robot is drawn at the env's reset pose.\n\n"
                + "\n\n".join(lines)
            )

    # ---- figure 9, shaping ----
    def retraining(self) -> None:
        if self.g("retrain-furnished") not in self.d.groups():
            return
        g = self.g("retrain-furnished")
        curves = {"(1) re-training after the room": {}, "(2) from scratch": {}}
        for metric, _ in plots.PANELS:
            curves["(1) re-training after the room"][metric] = self.d.curves(
                g, metric, "furnished", n=self.n_ep
            )
            curves["(2) from scratch"][metric] = self.d.curves(
                self.g("scratch-furnished"), metric, "furnished", n=self.n_ep
            )
        png = self.d.out / f"figure9{self.suffix}.png"
        plots.four_panel(
            curves,
            png,
            "Figure 9: continuous discounted CAQ in the furnished room",
            reference=self.reflex_reference("furnished"),
            reference_label="reflex only (furnished)",
        )
        re = curves["(1) re-training after the room"]

        room_units = self.d.curves(g, "units_created", "room", n=self.n_ep)
        units_room = np.nansum(room_units, axis=1)
        units_furn = np.nansum(re["units_created"], axis=1)
        s = self.d.summary(g)
        s0 = self.d.summary(self.g("scratch-furnished"))
        after = s["furnished/steps_to_learned"].to_numpy(float)
        scratch = s0["furnished/steps_to_learned"].to_numpy(float) if not s0.empty else np.array([])
        room_steps = float(s["room/steps"].iloc[0]) if "room/steps" in s else float("nan")
        cap = self._cap()
        rows = [
            ["units created in the room (first phase)", mean_sd(units_room)],
            [f"units created in the furnished room, first {self.n_ep} episodes", mean_sd(units_furn)],
            [
                "steps to learned in the furnished room after the room (re-training)",
                self._censored(after, cap),
            ],
            ["same, counting the room's steps too", self._censored(after + room_steps, cap + room_steps)],
            ["steps to learned in the furnished room from scratch", self._censored(scratch, cap)],
        ]
        self.sections.append(
            "## Figure 9 and the shaping effect\n\n"
            f"Re-training: continuous discounted CAQ learns {fmt(room_steps)} steps in the room, then goes "
            "on "
            "learning in the furnished room with the same map (the paper's figure 9 shows this phase). From "
            "scratch: the same learner in the furnished room only. Both furnished phases run at least "
            f"{self.n_ep * 250:,} steps and on until *learned* (at most 1 failure per episode over 5 "
            f"consecutive episodes), capped at {fmt(cap)} steps.\n\n![figure 9]({png.name})\n\n"
            + table(["quantity", "value"], rows)
        )
        fi = per_run(re["failures"], "initial", self.window)
        ff = per_run(re["failures"], "final", self.window)
        c = compare(ff, fi)
        if c:
            self.claims.append(
                Claim(
                    "§4 fig. 9",
                    "the room's strategies are not fully satisfactory in the furnished room, but "
                    "performance improves quite rapidly",
                    f"failures first {self.window} episodes {fmt(np.mean(fi))} → last {self.window} "
                    f"{fmt(np.mean(ff))}",
                    fmt_p(c.welch.p_value),
                    verdict(better("failures", c, 0.05)),
                    "final failures below initial failures, Welch p < 0.05",
                )
            )
        ratio = float(np.mean(units_furn) / np.mean(units_room)) if np.mean(units_room) > 0 else float("nan")
        self.claims.append(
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
        self.claims.append(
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
            self.claims.append(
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
            self.claims.append(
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
            self.claims.append(
                Claim(
                    "§4",
                    "shaping: learning the room first takes fewer total steps than learning the furnished "
                    "room from scratch",
                    f"total {fmt(np.mean(a_c))} vs scratch {fmt(np.mean(s_c))} (mean, unlearned runs at "
                    "the cap)",
                    "n/a: no run learned in either arm"
                    if not (np.isfinite(tot).any() or np.isfinite(scratch).any())
                    else (fmt_p(cs.welch.p_value) if cs else "n/a"),
                    verdict(bool(cs) and better("steps_to_learned", cs, 0.05)),
                    "mean total steps (censored at the cap) lower, Welch p < 0.05",
                )
            )

    def _cap(self) -> float:
        for spec in self.d.specs:
            if spec["group"] == self.g("scratch-furnished"):
                return float(spec["phases"][0]["steps"])
        return float("nan")

    @staticmethod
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

    # ---- collisions, neighbours, units, evaluation, throughput ----
    def safety_and_map(self) -> None:
        ep = self.d.episodes[self.d.episodes["group"].isin(self.paper_groups())]
        rows = []
        total = 0
        for (group, phase), part in ep.groupby(["group", "phase"], sort=True):
            n = int(part["collisions"].sum())
            if not str(group).startswith("reflex"):
                total += n
            rows.append([group, phase, str(len(part)), str(n), str(int(part["collisions"].max()))])
        ev = self.d.evaluation[self.d.evaluation["group"].isin(self.paper_groups())]
        ev_total = int(ev["collisions"].sum()) if not ev.empty else 0
        self.sections.append(
            "## Collisions at every stage\n\n"
            + table(["experiment", "phase", "episodes", "collisions", "max in one episode"], rows)
            + f"\n\nDeterministic evaluation episodes after learning: {ev_total} collisions in {len(ev)} "
            "episodes."
        )
        self.claims.append(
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
            s = self.d.summary(self.vg(am, rm))
            if s.empty:
                continue
            degs.append(s["mean_degree"].to_numpy(float))
            rows.append(
                [
                    self.vg(am, rm),
                    mean_sd(s["n_units"].to_numpy(float)),
                    mean_sd(s["mean_degree"].to_numpy(float)),
                ]
            )
        if degs:
            from scipy import stats as sps

            p = (
                float(sps.f_oneway(*degs).pvalue)
                if len(degs) > 1 and all(d.size > 1 for d in degs)
                else np.nan
            )
            means = [float(np.mean(d)) for d in degs]
            self.sections.append(
                "## The map at the end of learning\n\nUnits, and neighbours per unit (2 × edges / units), "
                f"after {self.n_ep * 250:,} steps, mean ± sd over runs.\n\n"
                + table(["method", "units", "neighbours per unit"], rows)
                + f"\n\nOne-way ANOVA of neighbours per unit across methods: p {p_text(p)}."
            )
            self.claims.append(
                Claim(
                    "§2.2",
                    "on average every unit is connected to about 5 others at the end, the same for every "
                    "method",
                    ", ".join(f"{r[0][4:]} {fmt(m)}" for r, m in zip(rows, means, strict=True)),
                    fmt_p(p),
                    verdict(all(4.0 <= m <= 6.0 for m in means) and (max(means) - min(means)) <= 1.0),
                    "every method's mean neighbours per unit in [4, 6] and within 1 of each other (ANOVA p "
                    "shown)",
                )
            )

    def evaluation(self) -> None:
        ev = self.d.evaluation
        if ev.empty:
            return
        rows = []
        for am, rm in VARIANTS:
            g = self.vg(am, rm)
            e = ev[ev["group"] == g]
            if e.empty:
                continue
            per = e.groupby("run_id")[list(METRICS)].mean()
            rows.append([g, *[mean_sd(per[m].to_numpy()) for m in METRICS]])
        for g in (self.g("retrain-furnished"), self.g("scratch-furnished")):
            e = ev[ev["group"] == g]
            if not e.empty:
                per = e.groupby("run_id")[list(METRICS)].mean()
                rows.append([g, *[mean_sd(per[m].to_numpy()) for m in METRICS]])
        n_eval = int(ev.groupby("run_id").size().max())
        self.sections.append(
            "## Deterministic evaluation after learning\n\n"
            f"{n_eval} episodes per run on evaluation seeds never used in training, "
            "`model.predict(obs, deterministic=True)`; per-run means, then mean ± sd over runs.\n\n"
            + table(["method", "failures", "reward", "steer [deg]"], rows)
        )
        s = self.d.runs[(self.d.runs["algo"] == "caq") & self.d.runs["group"].isin(self.paper_groups())]
        if "room/steps_per_second" in s:
            sps_ = s["room/steps_per_second"].to_numpy(float)
            self.claims.append(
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

    def discussion(self) -> str:
        """What the measurements suggest about the claims that do not reproduce. Every number and
        every comparison here is computed from the data; the sentences only change with them."""
        ref = self.reflex_reference()
        finals = {}
        for am, rm in VARIANTS:
            g = self.vg(am, rm)
            if g in self.d.groups():
                finals[g] = {
                    m: float(np.nanmean(per_run(self.curves(g, m), "final", self.window))) for m in METRICS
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
        furn = self.d.summary(self.g("retrain-furnished"))
        if not furn.empty and "furnished/steps_to_learned" in furn:
            learned = int(np.isfinite(furn["furnished/steps_to_learned"].to_numpy(float)).sum())
            ref_f = self.reflex_reference("furnished")
            late = float(
                np.nanmean(
                    per_run(
                        self.d.curves(self.g("retrain-furnished"), "units_created", "furnished", n=self.n_ep),
                        "final",
                        self.window,
                    )
                )
            )
            lines.append(
                f"- In the furnished room {learned} of {len(furn)} re-trained runs reached the learned "
                f"criterion within the cap; the reflex-only robot fails {fmt(ref_f['failures'])} times per "
                "episode there. "
                f"The map is still growing there ({fmt(late, 1)} new units per episode over episodes "
                f"{self.n_ep - self.window + 1}-{self.n_ep} of re-training, figure 9), each new unit "
                "starting from the reflex, so the policy keeps being rebuilt: the paper's 'learned after "
                "5,000 "
                "steps' "
                "does not happen here."
            )
        degs = self.d.runs.groupby("group")[["n_units", "mean_degree"]].median()
        if {self.g("retrain-furnished"), self.vg("continuous", "discounted")} <= set(degs.index):
            big, small = degs.loc[self.g("retrain-furnished")], degs.loc[self.vg("continuous", "discounted")]
            lines.append(
                f"- Neighbours per unit depend on the map's size more than on the method: "
                f"{fmt(small['mean_degree'])} with {fmt(small['n_units'], 0)} units after the room's 10,000 "
                f"steps, {fmt(big['mean_degree'])} with {fmt(big['n_units'], 0)} units after the furnished "
                "room (the paper's 'about 5' may describe larger maps than our 10,000-step room maps)."
            )
        return "\n".join(lines)

    def claims_table(self, other: dict[tuple[str, str], str] | None = None, other_name: str = "") -> str:
        """The claims table; with ``other`` (claim -> verdict of another column), that verdict beside."""
        if other is None:
            rows = [[c.source, c.claim, c.measured, c.p, f"**{c.holds}**", c.criterion] for c in self.claims]
            return table(["where", "claim", "measured", "p", "verdict", "criterion"], rows)
        rows = [
            [
                c.source,
                c.claim,
                c.measured,
                c.p,
                f"**{c.holds}**",
                other.get((c.source, c.claim), "n/a"),
                c.criterion,
            ]
            for c in self.claims
        ]
        return table(
            ["where", "claim", "measured", "p", "verdict", f"verdict, {other_name}", "criterion"], rows
        )

    def build(self, other: PaperReport | None = None, other_name: str = "") -> tuple[str, str]:
        """(report body, README summary). ``other``: a report built before whose verdicts are shown
        beside this one's (the safe reflex's table shows the paper reflex's verdicts)."""
        beside = (
            {(c.source, c.claim): c.holds for c in other.claims}
            if other is not None and other.claims
            else None
        )
        if self.n_ep == 0:
            return "", ""
        self.reflex()
        self.figures()
        self.trajectories()
        self.retraining()
        self.safety_and_map()
        self.evaluation()
        held = sum(c.holds == "holds" for c in self.claims)
        tested = sum(c.holds in ("holds", "does not hold") for c in self.claims)
        tag = f", {self.label}" if self.label else ""
        claims = (
            f"## Claims of section 4 and the conclusions{tag}\n\n{held} of {tested} tested claims hold. "
            "p: two-sided Welch t-test unless the criterion names another test; each criterion was written "
            "from the wording of the claim before any full-size result existed, and not changed after.\n\n"
            + self.claims_table(beside, other_name)
        )
        discussion = self.discussion()
        sections = self.sections
        if self.label:  # the same headings as the paper reflex's, told apart
            discussion = discussion.replace("\n", f" ({self.label})\n", 1)
            sections = [sec.replace("\n", f" ({self.label})\n", 1) for sec in sections]
        title = f"# The same experiments{tag}" if self.label else "# Reproduction of the paper (section 4)"
        body = title + "\n\n" + claims + "\n\n" + discussion + "\n\n" + "\n\n".join(sections)
        if beside is None:
            short = f"{held} of {tested} tested claims of the paper hold{tag}.\n\n" + table(
                ["where", "claim", "measured", "verdict"],
                [[c.source, c.claim, c.measured, c.holds] for c in self.claims],
            )
        else:
            short = f"{held} of {tested} tested claims of the paper hold{tag}.\n\n" + table(
                ["where", "claim", "measured", "verdict", f"verdict, {other_name}"],
                [
                    [c.source, c.claim, c.measured, c.holds, beside.get((c.source, c.claim), "n/a")]
                    for c in self.claims
                ],
            )
        return body, short


# --------------------------------------------------------------------------------------------------
# Baselines
# --------------------------------------------------------------------------------------------------


def _baseline_metrics(d: Data, budget: str) -> dict[str, dict[str, np.ndarray]]:
    out: dict[str, dict[str, np.ndarray]] = {}
    for group in BASELINE_GROUPS:
        s = d.summary(group, budget)
        if s.empty:
            continue
        out[group] = {
            "eval_failures": s["eval/failures"].to_numpy(float),
            "eval_reward": s["eval/reward"].to_numpy(float),
            "cum_failures": s["room/cum_failures"].to_numpy(float),
            "cum_collisions": s["room/cum_collisions"].to_numpy(float),
            "steps_to_learned": s["room/steps_to_learned"].to_numpy(float),
            "wall_to_learned": s["room/wall_to_learned"].to_numpy(float),
            "steps_per_second": s["room/steps_per_second"].to_numpy(float),
            "steps": s["room/steps"].to_numpy(float),
        }
    return out


BASELINE_TESTED = (
    ("eval_failures", "failures per evaluation episode", False),
    ("eval_reward", "reward per evaluation episode", True),
    ("cum_failures", "failures during learning (cumulative)", False),
    ("cum_collisions", "collisions during learning (cumulative)", False),
)


def baselines_section(d: Data) -> tuple[str, str]:
    budgets = [b for b in dict.fromkeys(d.runs[d.runs["group"].isin(PEER_GROUPS)]["budget"]) if b]
    budget_steps = {sp["budget"]: sp["phases"][0]["steps"] for sp in d.specs if sp.get("budget")}
    budgets.sort(key=lambda b: budget_steps.get(b, 0))
    if not budgets:
        return "", ""
    peers = {"dqn": "DQN", "ppo": "PPO", "sac": "SAC", "residual-sac": "residual SAC"}
    present = [name for g, name in peers.items() if g in set(d.runs["group"])]
    names = ", ".join(present[:-1]) + (" and " if len(present) > 1 else "") + present[-1] if present else ""
    parts = [f"# CAQ against SB3's {names}"]
    summary_parts = []
    settings = {}
    for spec in d.specs:
        if spec.get("budget") and spec["group"] in BASELINE_GROUPS and spec["algo"] != "reflex":
            settings[spec["group"]] = (
                spec["algo"],
                spec["phases"][0]["env_id"],
                spec["hyperparams_source"],
                spec["hyperparams"],
                spec["n_envs"],
            )
    rows = [
        [g, a, env, src, str(n), ", ".join(f"{k}={v}" for k, v in hp.items())]
        for g, (a, env, src, hp, n) in sorted(settings.items(), key=lambda kv: BASELINE_GROUPS.index(kv[0]))
    ]
    parts.append(
        "## Settings\n\n"
        + table(["group", "algorithm", "env", "settings from", "n_envs", "values"], rows)
        + (
            "\n\nresidual-sac is SAC learning a correction added to the env's reflex (residual policy "
            "learning, Silver et al. 2018, Johannink et al. 2019: `sb3_cq.ResidualReflexWrapper`; "
            "executed action clip(reflex(obs) + scale · a, −1, 1)); the wrapper is part of the agent, "
            "in learning and in the evaluation through `model.predict`."
            if "residual-sac" in settings
            else ""
        )
    )
    for budget in budgets:
        m = _baseline_metrics(d, budget)
        steps = max(sp["phases"][0]["steps"] for sp in d.specs if sp.get("budget") == budget)
        n_eval = int(d.evaluation[d.evaluation["budget"].fillna("") == budget].groupby("run_id").size().max())
        rows = []
        for algo, v in m.items():
            learned = v["steps_to_learned"]
            rows.append(
                [
                    algo,
                    str(v["eval_reward"].size),
                    *[_iqm_cell(v[key]) for key, _, _ in BASELINE_TESTED],
                    f"{fmt(_censored_median(learned))} ({int(np.isfinite(learned).sum())}/{learned.size})",
                    fmt(_censored_median(v["wall_to_learned"]), 1),
                    fmt(float(np.nanmedian(v["steps_per_second"])), 0),
                ]
            )
        header = [
            "algorithm",
            "runs",
            *[f"{label}: IQM [95% CI]" for _, label, _ in BASELINE_TESTED],
            "steps to learned: median (runs learned)",
            "wall-clock to learned [s], median",
            "learn() steps/s, median",
        ]
        main = table(header, rows)
        # probability of improvement and Welch + Holm, each CAQ group vs each other group
        tests, poi_rows = [], []
        pairs = [
            (mine, other)
            for mine in CAQ_GROUPS
            for other in (*PEER_GROUPS, "reflex", *(["caq"] if mine == "caq-tuned" else []))
            if mine in m and other in m
        ]
        for mine, other in pairs:
            for key, label, higher in BASELINE_TESTED:
                a, b = m[mine][key], m[other][key]
                a, b = a[np.isfinite(a)], b[np.isfinite(b)]
                if a.size == 0 or b.size == 0:
                    continue
                p, lo, hi = st.poi_ci(a, b, higher_is_better=higher)
                t = st.welch_t(a, b) if a.size > 1 and b.size > 1 else None
                tests.append((other, label, t))
                poi_rows.append(
                    [
                        f"{CAQ_GROUPS[mine]} vs {other}",
                        label,
                        f"{fmt(p)} [{fmt(lo)}, {fmt(hi)}]",
                        fmt(float(np.mean(a) - np.mean(b))),
                        fmt_p(t.p_value) if t else "n/a",
                    ]
                )
        valid = [t.p_value for _, _, t in tests if t is not None]
        adjusted = iter(st.holm(valid)) if valid else iter(())
        for row, (_, _, t) in zip(poi_rows, tests, strict=True):
            row.append(fmt_p(next(adjusted)) if t is not None else "n/a")
        poi = table(
            [
                "comparison",
                "metric",
                "P(CAQ group better) [95% CI]",
                "mean difference (CAQ group − other)",
                "p (Welch)",
                "p (Holm)",
            ],
            poi_rows,
        )
        figs = []
        for metric, label in (
            ("failures", "failures per episode"),
            ("reward", "reward per episode"),
            ("steer", "steer per episode [deg]"),
            ("collisions", "collisions per episode"),
        ):
            curves = {a: d.curves(a, metric, budget=budget) for a in m}
            png = d.out / f"baselines-{budget}-{metric}.png"
            n_points = max(c.shape[1] for c in curves.values())
            plots.metric_curves(
                curves,
                250.0,
                png,
                label,
                f"On-line learning, {budget} steps: {label}",
                smooth=1 if n_points <= 60 else 10,
                counts=metric in ("failures", "collisions"),
                symlog=10.0 if metric == "reward" else None,
            )
            figs.append(f"![{metric}]({png.name})")
        parts.append(
            f"## Budget {budget} ({steps:,} steps)\n\n"
            f"Evaluation: deterministic policy after learning, {n_eval} episodes per run on seeds never "
            "used in "
            "training. IQM = interquartile mean over runs (rliable's metric) with a 95% percentile-bootstrap "
            "CI over runs (one task, so the stratified bootstrap is the bootstrap over runs). *Learned*: "
            "at most 1 failure per episode over 5 consecutive training episodes; runs that never got there "
            "count as not learned (the median is then over all runs with them at +∞). Throughput: env steps "
            "per second of the whole learn() call, on this shared machine.\n\n"
            + main
            + "\n\nProbability of improvement (rliable; for failures and collisions, fewer is better) and "
            "Welch t-tests, Holm-corrected over every test of this budget:\n\n"
            + poi
            + "\n\n"
            + "\n\n".join(figs)
        )
        short_rows = [[r[0], r[1], r[2], r[3], r[4], r[-3], r[-1]] for r in rows]
        summary_parts.append(
            f"**Budget {budget}** ({steps:,} steps; IQM over runs [95% bootstrap CI])\n\n"
            + table(
                [
                    "algorithm",
                    "runs",
                    "failures per eval. episode",
                    "reward per eval. episode",
                    "failures during learning",
                    "steps to learned (runs learned)",
                    "learn() steps/s",
                ],
                short_rows,
            )
        )
    finding = baselines_findings(d, budgets)
    if finding:
        parts.insert(1, finding)
        summary_parts.insert(0, finding.replace("## What the measurements suggest\n\n", ""))
    return "\n\n".join(parts), "\n\n".join(summary_parts)


def baselines_findings(d: Data, budgets: list[str]) -> str:
    """Computed, per budget: who scores best after learning, and who fails and collides least while
    learning. The sentences change with the data."""
    lines = []
    for budget in budgets:
        m = _baseline_metrics(d, budget)
        learners = {a: v for a, v in m.items() if a != "reflex"}
        if "caq" not in learners or len(learners) < 2:
            continue
        reward = {a: st.iqm(v["eval_reward"][np.isfinite(v["eval_reward"])]) for a, v in learners.items()}
        cum = {a: st.iqm(v["cum_failures"]) for a, v in learners.items()}
        coll = {a: int(np.nansum(v["cum_collisions"])) for a, v in learners.items()}
        best = max(reward, key=reward.get)
        safest = min(cum, key=cum.get)
        text = (
            f"- {budget} steps: the best final policy (IQM evaluation reward) is {best}'s "
            f"({fmt(reward[best])}; CAQ {fmt(reward['caq'])}"
            + (f", CAQ tuned {fmt(reward['caq-tuned'])}" if "caq-tuned" in reward else "")
            + ")"
        )
        if "reflex" in m:
            text += f"; the reflex-only robot scores {fmt(st.iqm(m['reflex']['eval_reward']))}"
        text += (
            f". The fewest failures while learning are {safest}'s (IQM {fmt(cum[safest])} over the run; "
            + ", ".join(f"{a} {fmt(v)}" for a, v in cum.items() if a != safest)
            + "); collisions while learning, summed over seeds: "
            + ", ".join(f"{a} {v}" for a, v in coll.items())
            + "."
        )
        lines.append(text)
    shot = moonshot(d)
    if shot and lines:
        lines.append(shot)
    return "## What the measurements suggest\n\n" + "\n".join(lines) if lines else ""


def _budget_steps(d: Data, budget: str) -> float:
    """A budget's steps, from the specs of its runs, else from its name ("10k" = 10,000)."""
    steps = [sp["phases"][0]["steps"] for sp in d.specs if sp.get("budget") == budget]
    if steps:
        return float(max(steps))
    match = re.fullmatch(r"(\d+)(k?)", budget)
    return float(int(match[1]) * (1000 if match[2] else 1)) if match else float("nan")


def _planned_budgets(d: Data) -> list[str]:
    """Every budget of the suite's plan, the runs present and the missing ones (a partial suite)."""
    names = {str(b) for b in d.runs["budget"] if b}
    for run_id in d.meta.get("missing_runs") or []:
        for group in BASELINE_GROUPS:
            match = re.fullmatch(rf"{re.escape(group)}-(.+)-s\d+", run_id)
            if match:
                names.add(match[1])
    return sorted(names, key=lambda b: _budget_steps(d, b))


def _missing(d: Data, group: str, budget: str) -> list[str]:
    prefix = f"{group}-{budget}-s"
    return [
        r for r in d.meta.get("missing_runs") or [] if r.startswith(prefix) and r[len(prefix) :].isdigit()
    ]


def moonshot(d: Data) -> str:
    """The moonshot, computed: tuned CAQ at the suite's shortest budget (10,000 steps) reaches the
    evaluation reward of the best peer (DQN, PPO, SAC, residual SAC; by IQM evaluation reward) at the
    longest budget (100,000 steps), with at most a tenth of that peer's failures while learning.
    "not measurable" while a run it needs is missing."""
    budgets = _planned_budgets(d)
    if "caq-tuned" not in set(d.runs["group"]) and not any(_missing(d, "caq-tuned", b) for b in budgets):
        return ""
    if len(budgets) < 2:
        return (
            "- Moonshot (tuned CAQ at the short budget reaches the best baseline's evaluation reward at the "
            "long one, with at most a tenth of its failures while learning): **not measurable**, the suite "
            f"has a single budget ({', '.join(budgets) or 'none'})."
        )
    short, long = budgets[0], budgets[-1]
    head = (
        f"- Moonshot: tuned CAQ at {fmt(_budget_steps(d, short))} steps reaches the evaluation reward of the "
        f"best baseline (DQN/PPO/SAC/residual SAC) at {fmt(_budget_steps(d, long))} steps, with at most a "
        "tenth of its failures while learning"
    )
    needed = [("caq-tuned", short), *((g, long) for g in PEER_GROUPS)]
    absent = [f"{g} ({b})" for g, b in needed if _missing(d, g, b) or d.summary(g, b).empty]
    if absent:
        return f"{head}: **not measurable** (runs missing: {', '.join(absent)})."
    mine = _baseline_metrics(d, short)["caq-tuned"]
    peers = {g: v for g, v in _baseline_metrics(d, long).items() if g in PEER_GROUPS}
    reward = {g: st.iqm(v["eval_reward"]) for g, v in peers.items()}
    best = max(reward, key=reward.get)
    r_mine, f_mine = st.iqm(mine["eval_reward"]), st.iqm(mine["cum_failures"])
    f_best = st.iqm(peers[best]["cum_failures"])
    reward_ok, failures_ok = r_mine >= reward[best], f_mine <= 0.1 * f_best
    ratio = f_mine / f_best if f_best > 0 else np.inf
    return (
        f"{head}: **{verdict(reward_ok and failures_ok)}**. Evaluation reward (IQM [95% CI]): tuned CAQ "
        f"{_iqm_cell(mine['eval_reward'])} at {short} vs {best} {_iqm_cell(peers[best]['eval_reward'])} "
        f"at {long} (the best of " + ", ".join(f"{g} {fmt(v)}" for g, v in reward.items()) + f"): "
        f"{'reached' if reward_ok else 'not reached'}. Failures while learning (IQM per run): "
        f"{fmt(f_mine)} vs {best}'s {fmt(f_best)} (ratio {fmt(ratio, 3)}, "
        f"needed ≤ 0.10): {'within' if failures_ok else 'over'} a tenth. Point estimates decide; the "
        "intervals say how firmly."
    )


def _iqm_cell(x: np.ndarray) -> str:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size < 2:
        return fmt(float(x[0])) if x.size else "n/a"
    v, lo, hi = st.iqm_ci(x)
    return f"{fmt(v)} [{fmt(lo)}, {fmt(hi)}]"


def _censored_median(x: np.ndarray) -> float:
    x = np.asarray(x, float)
    if x.size == 0:
        return float("nan")
    med = float(np.median(np.where(np.isfinite(x), x, np.inf)))
    return med if np.isfinite(med) else float("nan")


# --------------------------------------------------------------------------------------------------
# The whole report
# --------------------------------------------------------------------------------------------------


def header(d: Data) -> str:
    m = d.meta
    seeds: dict[str, list[int]] = {}
    for spec in d.specs:
        key = spec["group"] + (f" ({spec['budget']})" if spec.get("budget") else "")
        seeds.setdefault(key, []).append(int(spec["seed"]))
    seed_rows = [[k, _ranges(sorted(v))] for k, v in sorted(seeds.items())]
    versions = ", ".join(f"{k} {v}" for k, v in m["versions"].items())
    return "\n".join(
        [
            f"# Benchmark report: `{m['suite']}` suite",
            "",
            f"- command: `{command_text(m)}`",
            f"- backend: {m['backend']}; {m['n_runs']} runs; started {m['started_utc']} UTC, finished "
            f"{m['finished_utc']} UTC ({fmt(m['wall_seconds'] / 60, 1)} min)",
            f"- machine: {m['cpu']}, {m['cores']} cores, {m['ram']} RAM; {m['platform']}; Python "
            f"{m['python']}; "
            f"load average at start {', '.join(f'{x:.2f}' for x in m['loadavg_at_start'])} "
            "(the machine was shared: throughput figures are noisy, compare them as ratios)",
            f"- packages: {versions}",
            code_line(d),
            *[f"- note: {n}" for n in d.meta.get("notes") or []],
            partial_line(d),
            "- rebuild this report from the CSVs: `python -m benchmarks.report " + _rel(d.out) + "`",
            "",
            "Seeds (training; evaluation uses seeds 1,000,003 + 1,000 × seed + k, never used in training):",
            "",
            table(["experiment", "seeds"], seed_rows),
            "",
            "Definitions: an episode is 250 steps; *failures* = steps out of the lane, *reward* = the "
            "paper's "
            "reward summed, *steer* = sum of |steering| [deg], *units created* = new ITPM units in the "
            "episode. "
            "*Initial/final performance* = per-run mean over the first/last 5 training episodes (of the "
            "paper's "
            "40; fewer in the quick suite). "
            "*Learned* = at most 1 failure per episode over 5 consecutive episodes. p-values are two-sided.",
            "",
            "Raw data: `runs.csv` (one row per run), `episodes/<run_id>.csv` (every training episode), "
            "`evaluation.csv`, `trajectories.csv`, `specs.json`, `meta.json`.",
        ]
    )


def command_text(meta: dict[str, Any]) -> str:
    """The command as the user typed it: a run through ``benchmarks.frozen`` records the inner
    ``benchmarks.suite`` command (with ``--out`` back into the tree), so write the outer one."""
    command = str(meta.get("command") or "")
    if "--note" in command:  # the note has its own line in the header
        words = shlex.split(command)
        i = words.index("--note")
        command = " ".join(map(shlex.quote, [*words[:i], "--note", "…", *words[i + 2 :]]))
    sha = (meta.get("environment") or {}).get("BENCH_CODE_COMMIT")
    if not sha or "benchmarks.suite" not in command:
        return command
    args = shlex.split(command.split("benchmarks.suite", 1)[1])
    if "--out" in args:
        i = args.index("--out")
        # frozen's default --out: <its tree>/benchmarks/results/<suite> (whichever checkout rebuilds this)
        default = f"benchmarks/results/{args[0]}" if args else ""
        if i + 1 < len(args) and default and Path(args[i + 1]).as_posix().endswith("/" + default):
            del args[i : i + 2]
    suite, rest = args[0], args[1:]
    return " ".join(["python -m benchmarks.frozen", suite, "--commit", sha[:12], *map(shlex.quote, rest)])


def code_line(d: Data) -> str:
    """Which code the runs used: the commit, and the per-run hash of the env's and the algorithm's
    source (``runs.code_version``), so that a suite collected over several sessions says so."""
    m = d.meta
    dirty = m.get("git_dirty_paths") or []
    env = m.get("environment") or {}
    sessions = m.get("sessions") or []
    if len(sessions) > 1:
        lines = ["- collected over several sessions (`--resume`), each running the runs still missing:"]
        for k, ses in enumerate(sessions, 1):
            executed = ses.get("runs_executed")
            lines.append(
                f"  {k}. `{command_text(ses)}`: git {str(ses.get('git_commit') or '?')[:12]}, "
                f"{executed if executed is not None else 'an unrecorded number of'} "
                f"runs executed, {ses.get('backend')}, "
                f"until {ses.get('finished_utc')} UTC"
            )
        if "code_version" in d.runs:
            per_algo = d.runs.groupby("algo")["code_version"].agg(lambda v: ", ".join(sorted(set(v))))
            lines.append(
                "- env + algorithm source hash per algorithm: "
                + "; ".join(f"{a}: {v}" for a, v in per_algo.items())
            )
        return "\n".join(lines)
    line = f"- code: git {m['git_commit'][:12]}"
    if env.get("BENCH_CODE_COMMIT"):
        line += (
            " (run from an exported copy of that commit, `git archive`, so that edits to the shared tree"
            " during the run did not reach it)"
        )
    elif dirty:
        line += f" with uncommitted changes in {', '.join(dirty)}"
    if "code_version" in d.runs:
        versions = d.runs["code_version"].value_counts()
        if len(versions) == 1:
            line += f"; every run used the same env + algorithm source (hash {versions.index[0]})"
        else:
            line += "; **runs used different env/algorithm sources**: " + ", ".join(
                f"{v} ({n} runs)" for v, n in versions.items()
            )
    return line


def partial_line(d: Data) -> str:
    missing = d.meta.get("missing_runs") or []
    planned = d.meta.get("n_planned", len(d.runs))
    if not missing:
        return f"- complete: all {planned} planned runs are present"
    return (
        f"- **PARTIAL: {planned - len(missing)} of {planned} planned runs are present**; missing "
        f"(not run before the deadline): {', '.join(missing)}"
    )


def _ranges(v: list[int]) -> str:
    if v and v == list(range(v[0], v[-1] + 1)):
        return f"{v[0]}-{v[-1]} ({len(v)})" if len(v) > 1 else str(v[0])
    return ", ".join(map(str, v))


def _rel(p: Path) -> str:
    try:
        return str(Path(p).resolve().relative_to(Path(__file__).resolve().parent.parent))
    except ValueError:
        return str(p)


def build_report(out: Path, log: Callable[[str], None] | None = None) -> Path:
    """Write every plot, ``report.md`` and ``summary.md`` (the README's results section) into ``out``."""
    d = load(out)
    paper = PaperReport(d)
    paper_body, paper_claims = paper.build()
    # the paper suite's second column: the same experiments with the safe reflex (groups "-safe"),
    # its claims table showing the paper reflex's verdicts beside its own
    safe = PaperReport(d, suffix="-safe", label="with the safe reflex")
    safe_body, safe_claims = safe.build(other=paper, other_name="paper reflex")
    base_body, base_summary = baselines_section(d)
    report = "\n\n".join(x for x in (header(d), paper_body, safe_body, base_body) if x) + "\n"
    (d.out / "report.md").write_text(report)
    rel = _rel(d.out)
    summary = [
        f"From [{rel}/report.md]({rel}/report.md), written by `{command_text(d.meta)}` "
        f"({d.meta['finished_utc']} UTC, {d.meta['backend']})."
    ]
    summary.append(partial_line(d)[2:] + ".")
    if paper_claims:
        summary.append(paper_claims)
    if safe_claims:
        summary.append(safe_claims)
    if base_summary:
        summary.append(base_summary)
    (d.out / "summary.md").write_text("\n\n".join(summary) + "\n")
    if log:
        log(f"wrote {d.out / 'report.md'}")
    return d.out / "report.md"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.report")
    parser.add_argument("results", type=Path, help="a suite's results folder, e.g. benchmarks/results/paper")
    args = parser.parse_args(argv)
    if not (args.results / "runs.csv").exists():
        parser.error(f"{args.results} holds no runs.csv: run `python -m benchmarks.suite ...` first")
    print(build_report(args.results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
