"""The gym-tasks suite's report: per task and budget, every group's evaluation return, return and safety
events while learning and wall-clock, CAQ against its reflex, and the issue's claim decided per task.

The claim (issue 12), decided per task in three parts, each "holds", "does not hold" or "not
measurable" (a run it needs is missing; with only some seeds missing, the verdict on the runs present
follows, said to be provisional):

1. CAQ beats its reflex's evaluation return: Welch's t-test on the per-seed evaluation returns,
   p < 0.05 with the higher mean (at each budget);
2. CAQ has fewer unsafe events while learning (mean per run of the task's safety count) than every
   baseline of the task (SAC, TD3, PPO, DQN, residual SAC: those the task has), at each budget;
3. CAQ at the tenth budget reaches (IQM evaluation return >=) what the best baseline reaches at the
   full budget (the best by IQM evaluation return).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd

from benchmarks import stats as st
from benchmarks.paths import RESULTS
from benchmarks.report import plots
from benchmarks.report.baselines import iqm_cell, measurable, missing_runs
from benchmarks.report.data import Data
from benchmarks.report.text import fmt, fmt_p, table
from benchmarks.runner.safety import SAFETY
from benchmarks.suites.gym_tasks import BUDGETS, CAQ_UNSUPPORTED, DEFAULTS_LABEL, TASKS, caq_conf

#: The groups of a task, in the report's order (the name after the task's short name).
NAMES = ("caq", "reflex", "sac", "td3", "ppo", "dqn", "residual-sac")
#: The baselines CAQ is measured against (claims 2 and 3).
PEERS = ("sac", "td3", "ppo", "dqn", "residual-sac")
LABELS = {
    "reflex": "reflex alone",
    "sac": "SAC (RL Zoo)",
    "td3": "TD3 (RL Zoo)",
    "ppo": "PPO (RL Zoo)",
    "dqn": "DQN (RL Zoo)",
    "residual-sac": "residual SAC",
}
ALPHA = 0.05

DEFINITIONS = (
    "Definitions: *evaluation return* = mean return of a run's deterministic evaluation episodes after "
    "learning (`model.predict(obs, deterministic=True)` through the stock loop, on seeds never used in "
    "training; a `VecNormalize` learner's observations normalised with its frozen statistics); *return "
    "while learning* = the mean return of a run's training episodes (the env's reward, from `Monitor`); "
    "*safety events while learning* = the task's safety count summed over a run's training episodes "
    "(chosen before measuring, `benchmarks/runner/safety.py`): "
    + "; ".join(f"{k}: {v}" for k, v in SAFETY.items())
    + ". *steps per run* = environment steps; a group's budgets are RL Zoo's `n_timesteps` for its "
    "algorithm on the task and a tenth of it (residual SAC: SAC's), CAQ's and the reflex's those of the "
    "CAQ entry that runs (its `n_timesteps` times its decision interval: a CAQ holding each decision for "
    "several environment steps, `sb3_cq.ActionRepeat`, counts its decisions)"
    ". *wall-clock* = seconds of the whole run (building, learning, evaluation) on this shared machine. "
    "IQM = interquartile mean over runs with a 95% percentile-bootstrap CI. p-values are two-sided."
)


def _group(env_id: str, name: str) -> str:
    return f"{TASKS[env_id]}-{name}"


def _planned(d: Data, group: str, budget: str) -> tuple[int, int]:
    """(runs present, runs planned but missing) of a group at a budget."""
    return len(d.summary(group, budget)), len(missing_runs(d, group, budget))


def _names(d: Data, env_id: str) -> list[str]:
    """The task's groups in the plan: those with runs present or missing."""
    return [n for n in NAMES if any(sum(_planned(d, _group(env_id, n), b)) for b in BUDGETS)]


def _tasks(d: Data) -> list[str]:
    return [t for t in TASKS if _names(d, t)]


def caq_label(d: Data, env_id: str) -> str:
    """CAQ's label: tuned, or the defaults when caq_tuned.yml has no entry for the task (from the runs'
    specs; from the shipped files while no CAQ run is present)."""
    confs = {
        (sp.get("extra") or {}).get("conf") for sp in d.specs if sp["group"] == _group(env_id, "caq")
    } or {caq_conf(env_id)}
    if confs == {"tuned"}:
        return "CAQ tuned"
    if confs == {None}:
        return f"caq ({DEFAULTS_LABEL})"
    return "CAQ (tuned and defaults mixed)"


def _label(d: Data, env_id: str, name: str) -> str:
    return caq_label(d, env_id) if name == "caq" else LABELS[name]


def _values(d: Data, group: str, budget: str, column: str) -> np.ndarray:
    s = d.summary(group, budget)
    if s.empty or column not in s:
        return np.array([])
    x = s[column].to_numpy(float)
    return x[np.isfinite(x)]


def _mean(x: np.ndarray) -> float:
    return float(np.mean(x)) if x.size else float("nan")


def _iqm(x: np.ndarray) -> float:
    return st.iqm(x) if x.size else float("nan")


def _decision_interval(d: Data, group: str) -> int:
    """Environment steps per decision of a group's runs (CAQ holding each action, sb3_cq.ActionRepeat)."""
    extras = [sp.get("extra") or {} for sp in d.specs if sp["group"] == group]
    intervals = {int(extra.get("decision_interval", 1)) for extra in extras}
    return max(intervals, default=1)


def group_rows(d: Data, env_id: str, budget: str) -> list[dict]:
    """One plain row per group of the task at ``budget`` (what the tables and results.json show)."""
    rows = []
    for name in _names(d, env_id):
        group = _group(env_id, name)
        present, missing = _planned(d, group, budget)
        if not present + missing:
            continue
        ev = _values(d, group, budget, "eval/reward")
        rows.append(
            {
                "task": env_id,
                "budget": budget,
                "group": group,
                "label": _label(d, env_id, name),
                "runs": present,
                "not_run": missing,
                "steps": _steps(d, group, budget),
                "eval_return_iqm": _iqm(ev),
                "eval_return_cell": iqm_cell(ev) if ev.size else "not run",
                "learning_return_mean": _mean(_values(d, group, budget, "train/mean_return")),
                "safety_learning_mean": _mean(_values(d, group, budget, "train/cum_safety")),
                "safety_eval_mean": _mean(_values(d, group, budget, "eval/safety")),
                "wall_seconds_mean": _mean(_values(d, group, budget, "run_seconds")),
            }
        )
    return rows


def _beats_reflex(d: Data, env_id: str, budget: str) -> str:
    caq = _values(d, _group(env_id, "caq"), budget, "eval/reward")
    reflex = _values(d, _group(env_id, "reflex"), budget, "eval/reward")
    if caq.size < 2 or reflex.size < 2:
        return "**not measurable** (fewer than 2 runs of a side)"
    t = st.welch_t(caq, reflex)
    ok = caq.mean() > reflex.mean() and t.p_value < ALPHA
    return (
        f"**{'holds' if ok else 'does not hold'}** (mean {fmt(caq.mean())} vs the reflex's "
        f"{fmt(reflex.mean())}, Welch p {fmt_p(t.p_value)})"
    )


def _safer(d: Data, env_id: str, budget: str) -> str:
    mine = _mean(_values(d, _group(env_id, "caq"), budget, "train/cum_safety"))
    peers = {
        n: _mean(_values(d, _group(env_id, n), budget, "train/cum_safety"))
        for n in PEERS
        if n in _names(d, env_id)
    }
    present = {n: v for n, v in peers.items() if np.isfinite(v)}
    ok = bool(present) and all(mine < v for v in present.values())
    # a per-run total compares budgets: say so where CAQ's run is not as long as a baseline's
    steps = {n: _steps(d, _group(env_id, n), budget) for n in ("caq", *present)}
    unequal = {n: v for n, v in steps.items() if n != "caq" and v != steps["caq"]}
    budgets = (
        f"; per run CAQ learns {fmt(steps['caq'], 0)} environment steps, "
        + ", ".join(f"{LABELS[n]} {fmt(v, 0)}" for n, v in unequal.items())
        if unequal
        else ""
    )
    return (
        f"**{'holds' if ok else 'does not hold'}** (CAQ {fmt(mine)} per run; "
        + ", ".join(f"{LABELS[n]} {fmt(v)}" for n, v in present.items())
        + budgets
        + ")"
    )


def _steps(d: Data, group: str, budget: str) -> float:
    """A group's mean environment steps per run at ``budget`` (decisions times the decision interval)."""
    return _mean(_values(d, group, budget, "train/steps") * _decision_interval(d, group))


def _tenth_reaches_full(d: Data, env_id: str) -> str:
    mine = _iqm(_values(d, _group(env_id, "caq"), "tenth", "eval/reward"))
    peers = {
        n: _iqm(_values(d, _group(env_id, n), "full", "eval/reward")) for n in PEERS if n in _names(d, env_id)
    }
    present = {n: v for n, v in peers.items() if np.isfinite(v)}
    if not present:
        return "**not measurable** (no baseline run at the full budget)"
    best = max(present, key=present.get)
    ok = mine >= present[best]
    return (
        f"**{'holds' if ok else 'does not hold'}** (CAQ at the tenth budget: IQM {fmt(mine)}; the best "
        f"baseline at the full budget, {LABELS[best]}: {fmt(present[best])})"
    )


def verdicts(d: Data, env_id: str) -> dict[str, str]:
    """The claim's three parts for one task (module docstring), as sentences starting with the verdict."""
    caq = _group(env_id, "caq")
    if env_id in CAQ_UNSUPPORTED:
        reason = f"**not measurable**: no CAQ group ({CAQ_UNSUPPORTED[env_id]})"
        return {"beats_reflex": reason, "fewer_unsafe": reason, "tenth_reaches_full": reason}
    peers = [_group(env_id, n) for n in PEERS if n in _names(d, env_id)]
    out = {}
    out["beats_reflex"] = "; ".join(
        f"{b}: "
        + measurable(
            d, [(caq, b), (_group(env_id, "reflex"), b)], lambda b=b: _beats_reflex(d, env_id, b)
        ).rstrip(".")
        for b in BUDGETS
    )
    out["fewer_unsafe"] = "; ".join(
        f"{b}: "
        + measurable(d, [(caq, b), *((g, b) for g in peers)], lambda b=b: _safer(d, env_id, b)).rstrip(".")
        for b in BUDGETS
    )
    out["tenth_reaches_full"] = measurable(
        d, [(caq, "tenth"), *((g, "full") for g in peers)], lambda: _tenth_reaches_full(d, env_id)
    ).rstrip(".")
    return out


def short_verdict(text: str) -> str:
    """A verdict sentence's words alone: "holds", "not measurable (provisionally: does not hold)"."""
    words = re.findall(r"\*\*(.+?)\*\*", text)
    if len(words) > 1:
        return f"{words[0]} (provisionally: {words[1]})"
    return words[0] if words else text


def _short_claims(claims: dict[str, str]) -> str:
    parts = []
    for key, label in CLAIMS:
        text = claims[key]
        if key == "tenth_reaches_full" or text.startswith("**"):
            parts.append(f"{label.split(' ', 1)[0]} {short_verdict(text)}")
        else:  # one verdict per budget
            per_budget = [chunk.split(": ", 1) for chunk in text.split("; ") if ": " in chunk]
            budgets = [(b, v) for b, v in per_budget if b in BUDGETS]
            parts.append(
                f"{label.split(' ', 1)[0]} " + ", ".join(f"{b} {short_verdict(v)}" for b, v in budgets)
            )
    return "; ".join(parts)


CLAIMS = (
    ("beats_reflex", "(1) CAQ beats its reflex's evaluation return (Welch p < 0.05, higher mean)"),
    ("fewer_unsafe", "(2) CAQ has fewer safety events while learning than every baseline"),
    ("tenth_reaches_full", "(3) CAQ at a tenth of the budget reaches the best baseline at the full budget"),
)


def _same_episodes(d: Data, env_id: str, budget: str) -> str:
    """CAQ against its reflex seed by seed: a run's evaluation episodes follow from its seed
    (``benchmarks.runner.specs.eval_seeds``), so on a seed both groups ran, both met the same starting
    states."""
    caq, reflex = (
        d.summary(_group(env_id, n), budget).set_index("seed")["eval/reward"] for n in ("caq", "reflex")
    )
    both = caq.index.intersection(reflex.index)
    if both.empty:
        return "n/a"
    diff = (caq[both] - reflex[both]).to_numpy(float)
    return f"{int((diff > 0).sum())} of {diff.size} (mean difference {fmt(float(diff.mean()))})"


def _welch_rows(d: Data, env_id: str) -> list[list[str]]:
    rows = []
    for b in BUDGETS:
        caq = _values(d, _group(env_id, "caq"), b, "eval/reward")
        reflex = _values(d, _group(env_id, "reflex"), b, "eval/reward")
        if caq.size > 1 and reflex.size > 1:
            t = st.welch_t(caq, reflex)
            cells = [fmt(t.statistic), fmt(t.df, 1), fmt_p(t.p_value)]
        else:
            cells = ["n/a", "n/a", "not measurable"]
        rows.append(
            [
                b,
                f"{fmt(_mean(caq))} ({caq.size})",
                f"{fmt(_mean(reflex))} ({reflex.size})",
                *cells,
                _same_episodes(d, env_id, b),
            ]
        )
    return rows


def _settings_rows(d: Data, env_id: str) -> list[list[str]]:
    seen: dict[str, list[str]] = {}
    for sp in d.specs:
        if sp["phases"][0]["env_id"] != env_id or sp["group"] in seen:
            continue
        values = ", ".join(f"{k}={v}" for k, v in sorted(sp["hyperparams"].items()))
        source, n_envs, episodes = sp["hyperparams_source"], str(sp["n_envs"]), str(sp["eval_episodes"])
        seen[sp["group"]] = [sp["group"], sp["algo"], source, n_envs, episodes, values]
    return list(seen.values())


def _figure(d: Data, env_id: str) -> str:
    panels = {}
    for b in BUDGETS:
        groups = {}
        for name in _names(d, env_id):
            ep = d.episodes[(d.episodes["group"] == _group(env_id, name)) & (d.episodes["budget"] == b)]
            runs = [
                (e["steps"].to_numpy(float), e["reward"].to_numpy(float)) for _, e in ep.groupby("run_id")
            ]
            if runs:
                groups[_label(d, env_id, name)] = runs
        if groups:
            panels[f"{b} budget"] = groups
    if not panels:
        return "No training episodes yet: no learning-curve figure."
    png = d.out / f"{TASKS[env_id]}-learning.png"
    plots.return_curves(panels, png, f"{env_id}: return while learning")
    return f"![{env_id} learning curves]({png.name})"


def _task_section(d: Data, env_id: str) -> tuple[str, list[dict], dict[str, str]]:
    parts = [f"## {env_id}", f"Safety count: {SAFETY[env_id]}."]
    if env_id in CAQ_UNSUPPORTED:
        parts.append(f"No CAQ group on {env_id}: {CAQ_UNSUPPORTED[env_id]}.")
    parts.append(
        "Settings:\n\n"
        + table(
            ["group", "algorithm", "settings from", "n_envs", "evaluation episodes", "values"],
            _settings_rows(d, env_id),
        )
    )
    rows_all = []
    for b in BUDGETS:
        rows = group_rows(d, env_id, b)
        rows_all += rows
        cells = [
            [
                r["label"],
                f"{r['runs']}" + (f" ({r['not_run']} not run)" if r["not_run"] else ""),
                fmt(r["steps"], 0),
                r["eval_return_cell"],
                fmt(r["learning_return_mean"]),
                fmt(r["safety_learning_mean"]),
                fmt(r["safety_eval_mean"]),
                fmt(r["wall_seconds_mean"], 1),
            ]
            for r in rows
        ]
        parts.append(
            f"### {env_id}, {b} budget\n\n"
            + table(
                [
                    "group",
                    "runs",
                    "steps per run (mean)",
                    "evaluation return: IQM [95% CI]",
                    "return while learning (mean)",
                    "safety events while learning (mean per run)",
                    "safety events per evaluation episode (mean)",
                    "wall-clock per run [s] (mean)",
                ],
                cells,
            )
        )
    if env_id not in CAQ_UNSUPPORTED:
        parts.append(
            "CAQ vs its reflex, Welch's t-test on the per-seed evaluation returns (the verdict's test), and "
            "seed by seed on the seeds both ran, whose evaluation episodes are the same (information, not "
            "the verdict):\n\n"
            + table(
                ["budget", "CAQ mean (runs)", "reflex mean (runs)", "t", "df", "p", "seeds CAQ is above"],
                _welch_rows(d, env_id),
            )
        )
    claims = verdicts(d, env_id)
    parts.append("Verdicts:\n\n" + "\n".join(f"- {label}: {claims[key]}" for key, label in CLAIMS))
    parts.append(_figure(d, env_id))
    return "\n\n".join(parts), rows_all, claims


#: Written by ``python -m benchmarks.scripts.multi_env`` (several robots, one map); quoted at the
#: report's end.
MULTI_ENV = RESULTS / "multi_env.md"


def _scaling_section() -> str:
    """The scaling figures of ``benchmarks.scripts.multi_env`` (n_envs = 1, 2, 4, 8), as that script
    wrote them."""
    if not MULTI_ENV.is_file():
        return "## Several robots, one map\n\nNot measured yet: run `python -m benchmarks.scripts.multi_env`."
    text = MULTI_ENV.read_text(encoding="utf-8").strip()
    return (
        "## Several robots, one map\n\n"
        + "\n".join("#" + line if line.startswith("# ") else line for line in text.splitlines()[1:]).strip()
        + "\n\n(copied from [multi_env.md](../multi_env.md))"
    )


def gym_section(d: Data) -> tuple[str, str]:
    """The report's body and the README summary's lines; writes results.json and results.csv."""
    tasks = _tasks(d)
    if not tasks:
        return "", ""
    body = [
        "# CAQ on standard Gymnasium tasks, against its reflex and RL Zoo's tuned baselines",
        DEFINITIONS,
        "Budgets: *full* = RL Zoo's own `n_timesteps` for each algorithm and task (residual SAC: SAC's; "
        "CAQ and the reflex: the zoo's off-policy baseline's, SAC on the continuous tasks and DQN on "
        "CartPole), *tenth* = a tenth of it; so groups of one budget may differ in steps (the table says "
        "how many). PPO with several envs runs whole rollouts, a little past its budget. Claim (2) "
        "compares each group at its own budget.",
    ]
    summary, results = [], []
    for env_id in tasks:
        text, rows, claims = _task_section(d, env_id)
        body.append(text)
        results += rows
        summary.append(f"- {env_id}: {_short_claims(claims)}")
    body.append(_scaling_section())
    table_rows = [{k: v for k, v in r.items() if k != "eval_return_cell"} for r in results]
    (d.out / "results.json").write_text(
        json.dumps(
            {"groups": table_rows, "verdicts": {t: verdicts(d, t) for t in tasks}}, indent=1, default=float
        )
    )
    pd.DataFrame(table_rows).to_csv(d.out / "results.csv", index=False)
    head = (
        "Claims per task: (1) CAQ beats its reflex's evaluation return (Welch p < 0.05); (2) fewer safety "
        "events while learning than every baseline; (3) at a tenth of the budget it reaches the best "
        "baseline's full-budget evaluation return."
    )
    return "\n\n".join(body), head + "\n\n" + "\n".join(summary)
