"""The report's header: the command, the machine, the code that ran, the seeds, the definitions."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Any

from benchmarks.paths import ROOT
from benchmarks.report.data import Data
from benchmarks.report.text import fmt, table

#: The wallfollow suites' definitions (the gym-tasks report brings its own).
WALLFOLLOW_DEFINITIONS = (
    "Definitions: an episode is 250 steps; *failures* = steps out of the lane, *reward* = the "
    "paper's "
    "reward summed, *steer* = sum of |steering| [deg], *units created* = new ITPM units in the "
    "episode. "
    "*Initial/final performance* = per-run mean over the first/last 5 training episodes (of the "
    "paper's "
    "40; fewer in the quick suite). "
    "*Learned* = at most 1 failure per episode over 5 consecutive episodes. p-values are two-sided."
)


def header(d: Data, definitions: str = WALLFOLLOW_DEFINITIONS, compact: bool = False) -> str:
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
            partial_line(d, compact),
            "- rebuild this report from the CSVs: `python -m benchmarks.report " + repo_relative(d.out) + "`",
            "",
            "Seeds (training; evaluation uses seeds 1,000,003 + 1,000 × seed + k, never used in training):",
            "",
            table(["experiment", "seeds"], seed_rows),
            "",
            definitions,
            "",
            "Raw data: `runs.csv` (one row per run), `episodes/<run_id>.csv` (every training episode), "
            "`evaluation.csv`, `trajectories.csv`, `specs.json`, `meta.json`.",
        ]
    )


#: The suite module of a recorded command -> the command that runs it from an exported commit
#: (:mod:`benchmarks.suites.frozen`); ``benchmarks.suite``: the commits before benchmarks/ was split by
#: role, whose reports record that module (and were run by ``benchmarks.frozen``).
FROZEN = {
    "benchmarks.suites": "python -m benchmarks.suites.frozen",
    "benchmarks.suite": "python -m benchmarks.frozen",
}


def command_text(meta: dict[str, Any]) -> str:
    """The command as the user typed it: a run through :mod:`benchmarks.suites.frozen` records the inner
    ``benchmarks.suites`` command (with ``--out`` back into the tree), so write the outer one."""
    command = str(meta.get("command") or "")
    if "--note" in command:  # the note has its own line in the header
        words = shlex.split(command)
        i = words.index("--note")
        command = " ".join(map(shlex.quote, [*words[:i], "--note", "…", *words[i + 2 :]]))
    sha = (meta.get("environment") or {}).get("BENCH_CODE_COMMIT")
    if not sha:
        return command
    words = shlex.split(command)
    module = next((w for w in words if w in FROZEN), None)
    if module is None:
        return command
    args = words[words.index(module) + 1 :]
    if "--out" in args:
        i = args.index("--out")
        # frozen's default --out: <its tree>/benchmarks/results/<suite> (whichever checkout rebuilds this)
        default = f"benchmarks/results/{args[0]}" if args else ""
        if i + 1 < len(args) and default and Path(args[i + 1]).as_posix().endswith("/" + default):
            del args[i : i + 2]
    suite, rest = args[0], args[1:]
    return " ".join([FROZEN[module], suite, "--commit", sha[:12], *map(shlex.quote, rest)])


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


def partial_line(d: Data, compact: bool = False) -> str:
    """Whether every planned run is present, and which are not; ``compact``: the missing runs counted
    per group and budget (``pendulum-sac-full: 5 not run``) rather than named one by one."""
    missing = d.meta.get("missing_runs") or []
    planned = d.meta.get("n_planned", len(d.runs))
    if not missing:
        return f"- complete: all {planned} planned runs are present"
    listed = ", ".join(missing)
    if compact:
        counts: dict[str, int] = {}
        for run_id in missing:
            key = run_id.rsplit("-s", 1)[0]
            counts[key] = counts.get(key, 0) + 1
        listed = ", ".join(f"{k}: {n} not run" for k, n in counts.items())
    return (
        f"- **PARTIAL: {planned - len(missing)} of {planned} planned runs are present**; missing "
        f"(not run before the deadline): {listed}"
    )


def _ranges(v: list[int]) -> str:
    if v and v == list(range(v[0], v[-1] + 1)):
        return f"{v[0]}-{v[-1]} ({len(v)})" if len(v) > 1 else str(v[0])
    return ", ".join(map(str, v))


def repo_relative(p: Path) -> str:
    """``p`` relative to the repository's root (as the reports and the README link it), else as given."""
    try:
        return str(Path(p).resolve().relative_to(ROOT))
    except ValueError:
        return str(p)
