"""The baselines suite's report: CAQ against SB3's DQN, PPO, SAC and residual SAC, and the moonshot."""

from __future__ import annotations

import re
from collections.abc import Callable

import numpy as np

from benchmarks import stats as st
from benchmarks.report import plots
from benchmarks.report.data import BASELINE_GROUPS, CAQ_GROUPS, PEER_GROUPS, SEARCH_70_GROUP, TUNED, Data
from benchmarks.report.text import fmt, fmt_p, table, verdict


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
                    *[iqm_cell(v[key]) for key, _, _ in BASELINE_TESTED],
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
            for other in (
                *PEER_GROUPS,
                "reflex",
                *(["caq"] if mine != "caq" else []),
                *(["caq-tuned", SEARCH_70_GROUP] if mine == TUNED else []),
            )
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
            + (f", CAQ tuned {fmt(reward[TUNED])}" if TUNED in reward else "")
            + (
                f", CAQ tuned rounds 26-34 {fmt(reward[SEARCH_70_GROUP])}"
                if SEARCH_70_GROUP in reward
                else ""
            )
            + (f", CAQ tuned before round 26 {fmt(reward['caq-tuned'])}" if "caq-tuned" in reward else "")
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


def missing_runs(d: Data, group: str, budget: str) -> list[str]:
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
    if TUNED not in set(d.runs["group"]) and not any(missing_runs(d, TUNED, b) for b in budgets):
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
    needed = [(TUNED, short), *((g, long) for g in PEER_GROUPS)]
    return f"{head}: " + measurable(d, needed, lambda: _moonshot_verdict(d, short, long))


def measurable(d: Data, needed: list[tuple[str, str]], decide: Callable[[], str]) -> str:
    """``decide()``'s verdict when every (group, budget) in ``needed`` has all its planned runs;
    "**not measurable**" when one has none; with some seeds missing, "not measurable on the full plan"
    followed by the verdict on the runs present, said to be provisional."""
    absent = [f"{g} ({b})" for g, b in needed if missing_runs(d, g, b) or d.summary(g, b).empty]
    if any(d.summary(g, b).empty for g, b in needed):
        return f"**not measurable** (runs missing: {', '.join(absent)})."
    if absent:
        return (
            f"**not measurable** on the full plan (runs missing: {', '.join(absent)}); on the runs "
            "present, provisionally: " + decide()
        )
    return decide()


def _moonshot_verdict(d: Data, short: str, long: str) -> str:
    mine = _baseline_metrics(d, short)[TUNED]
    peers = {g: v for g, v in _baseline_metrics(d, long).items() if g in PEER_GROUPS}
    reward = {g: st.iqm(v["eval_reward"]) for g, v in peers.items()}
    best = max(reward, key=reward.get)
    r_mine, f_mine = st.iqm(mine["eval_reward"]), st.iqm(mine["cum_failures"])
    f_best = st.iqm(peers[best]["cum_failures"])
    reward_ok, failures_ok = r_mine >= reward[best], f_mine <= 0.1 * f_best
    ratio = f_mine / f_best if f_best > 0 else np.inf
    return (
        f"**{verdict(reward_ok and failures_ok)}**. Evaluation reward (IQM [95% CI]): tuned CAQ "
        f"{iqm_cell(mine['eval_reward'])} at {short} vs {best} {iqm_cell(peers[best]['eval_reward'])} "
        f"at {long} (the best of " + ", ".join(f"{g} {fmt(v)}" for g, v in reward.items()) + f"): "
        f"{'reached' if reward_ok else 'not reached'}. Failures while learning (IQM per run): "
        f"{fmt(f_mine)} vs {best}'s {fmt(f_best)} (ratio {fmt(ratio, 3)}, "
        f"needed ≤ 0.10): {'within' if failures_ok else 'over'} a tenth. Point estimates decide; the "
        "intervals say how firmly."
    )


def iqm_cell(x: np.ndarray) -> str:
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
