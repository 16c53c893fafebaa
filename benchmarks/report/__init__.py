"""Build the plots, the Markdown report and the README summary of a suite from its raw CSVs.

    python -m benchmarks.report benchmarks/results/paper

Reads only what :mod:`benchmarks.suites` wrote (``runs.csv``, ``episodes/*.csv``, ``evaluation.csv``,
``trajectories.csv``, ``meta.json``, ``specs.json``), so a report can be rebuilt without re-running.

Definitions used throughout (stated again at the top of every report):

- *final performance* of a run: its mean over the last ``WINDOW`` (5) training episodes of the paper's
  40 (episodes 36-40); *initial performance*: the mean over its first ``WINDOW`` episodes;
- *learned*: at most 1 failure per episode over 5 consecutive episodes (:func:`stats.steps_to_learned`);
- p-values are two-sided; "significant" means p < 0.001 where the paper claims "p < 0.001", else 0.05.

The package: :mod:`~benchmarks.report.data` (loading), :mod:`~benchmarks.report.paper` (the paper's
section 4), :mod:`~benchmarks.report.baselines`, :mod:`~benchmarks.report.gym` (the gym-tasks suites),
:mod:`~benchmarks.report.header`, and the shared
:mod:`~benchmarks.report.text` and :mod:`~benchmarks.report.comparison`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from benchmarks.report.baselines import baselines_findings, baselines_section, moonshot
from benchmarks.report.comparison import Claim, Comparison, better, compare, per_run
from benchmarks.report.data import (
    BASELINE_GROUPS,
    CAQ_GROUPS,
    LOWER_IS_BETTER,
    METRICS,
    PAPER_REFLEX,
    PEER_GROUPS,
    WINDOW,
    Data,
    load,
)
from benchmarks.report.gym import DEFINITIONS as GYM_DEFINITIONS
from benchmarks.report.gym import gym_section
from benchmarks.report.header import code_line, command_text, header, partial_line, repo_relative
from benchmarks.report.paper import PaperReport
from benchmarks.report.text import fmt, fmt_p, mean_sd, p_text, table, verdict
from benchmarks.suites.paper import EXPLORED_SUFFIX, SAFE_SUFFIX

__all__ = [
    "BASELINE_GROUPS",
    "CAQ_GROUPS",
    "LOWER_IS_BETTER",
    "METRICS",
    "PAPER_REFLEX",
    "PEER_GROUPS",
    "WINDOW",
    "Claim",
    "Comparison",
    "Data",
    "PaperReport",
    "baselines_findings",
    "baselines_section",
    "better",
    "build_report",
    "code_line",
    "command_text",
    "compare",
    "fmt",
    "fmt_p",
    "gym_section",
    "header",
    "load",
    "main",
    "mean_sd",
    "moonshot",
    "p_text",
    "partial_line",
    "per_run",
    "table",
    "verdict",
]


def build_report(out: Path, log: Callable[[str], None] | None = None) -> Path:
    """Write every plot, ``report.md`` and ``summary.md`` (the README's results section) into ``out``."""
    d = load(out)
    if str(d.meta.get("suite", "")).startswith("gym-"):
        return _build_gym_report(d, log)
    paper = PaperReport(d)
    paper_body, paper_claims = paper.build()
    # the paper suite's second column: the same experiments with the safe reflex (groups "-safe"),
    # its claims table showing the paper reflex's verdicts beside its own
    safe = PaperReport(d, suffix=SAFE_SUFFIX, label="with the safe reflex")
    safe_body, safe_claims = safe.build(others=[(paper, "paper reflex")])
    # the third column: the paper reflex, each learner with its settings from the exploratory phase
    # (groups "-explored"), with the two other columns' verdicts beside its own
    explored = PaperReport(d, suffix=EXPLORED_SUFFIX, label="with the explored settings")
    explored_body, explored_claims = explored.build(
        others=[(paper, "Table 1"), (safe, "safe reflex")], settings=True
    )
    base_body, base_summary = baselines_section(d)
    report = "\n\n".join(x for x in (header(d), paper_body, safe_body, explored_body, base_body) if x) + "\n"
    (d.out / "report.md").write_text(report)
    rel = repo_relative(d.out)
    summary = [
        f"From [{rel}/report.md]({rel}/report.md), written by `{command_text(d.meta)}` "
        f"({d.meta['finished_utc']} UTC, {d.meta['backend']})."
    ]
    summary.append(partial_line(d)[2:] + ".")
    if paper_claims:
        summary.append(paper_claims)
    if safe_claims:
        summary.append(safe_claims)
    if explored_claims:
        summary.append(explored_claims)
    if base_summary:
        summary.append(base_summary)
    (d.out / "summary.md").write_text("\n\n".join(summary) + "\n")
    if log:
        log(f"wrote {d.out / 'report.md'}")
    return d.out / "report.md"


def _build_gym_report(d: Data, log: Callable[[str], None] | None) -> Path:
    """The gym-tasks suites' report (:mod:`benchmarks.report.gym`): its own definitions, no paper part."""
    body, claims = gym_section(d)
    (d.out / "report.md").write_text(
        "\n\n".join(x for x in (header(d, GYM_DEFINITIONS, compact=True), body) if x) + "\n"
    )
    rel = repo_relative(d.out)
    summary = [
        f"From [{rel}/report.md]({rel}/report.md), written by `{command_text(d.meta)}` "
        f"({d.meta['finished_utc']} UTC, {d.meta['backend']}).",
        partial_line(d, compact=True)[2:] + ".",
        claims,
    ]
    (d.out / "summary.md").write_text("\n\n".join(x for x in summary if x) + "\n")
    if log:
        log(f"wrote {d.out / 'report.md'}")
    return d.out / "report.md"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.report")
    parser.add_argument("results", type=Path, help="a suite's results folder, e.g. benchmarks/results/paper")
    args = parser.parse_args(argv)
    if not (args.results / "runs.csv").exists():
        parser.error(f"{args.results} holds no runs.csv: run `python -m benchmarks.suites ...` first")
    print(build_report(args.results))
    return 0
