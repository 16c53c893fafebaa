"""Write the results page (docs/results.md) and the README's short summary from the committed summaries.

    python -m benchmarks.report.readme

In ``docs/results.md`` it replaces what lies between the ``<!-- section: results -->`` marker and the
next section marker with a fixed introduction followed by ``benchmarks/results/paper/summary.md`` and
``benchmarks/results/baselines/summary.md`` and ``benchmarks/results/gym-tasks/summary.md`` as
:mod:`benchmarks.report` wrote them (links re-rooted for
the docs/ folder). In ``README.md`` it replaces the ``<!-- section: summary -->`` section with the
headline lines of those summaries, the tuned settings' held-out choice
(``benchmarks/results/tuning/report.md``), the fresh-seed confirmations of CAQ against its reflex on
Gymnasium tasks (:data:`CONFIRMATIONS`, ``benchmarks.scripts.tune_gym --no-write`` reports) and the
learning-curve pictures. No number in either is typed by hand.
"""

from __future__ import annotations

import re
from pathlib import Path

from benchmarks.paths import ROOT

MARKER = "<!-- section: results -->"
SUMMARY_MARKER = "<!-- section: summary -->"
HEADLINE = re.compile(r"^(\d+ of \d+ tested claims|complete|partial)")  # a paper summary's headline lines
PICTURES = (
    ("benchmarks/results/paper/figure3.png", "the paper's figure 3, discounted: discrete vs continuous"),
    ("benchmarks/results/baselines/baselines-10k-reward.png", "reward per episode while learning, 10k"),
    ("benchmarks/results/baselines/baselines-10k-failures.png", "failures per episode while learning, 10k"),
)

#: The fresh-seed confirmations of claim (1) on Gymnasium tasks (benchmarks.scripts.tune_gym's docstring:
#: fixed before they ran, 100 evaluation episodes per seed): (env id, report).
CONFIRMATIONS = (
    ("Pendulum-v1", "benchmarks/results/tuning/gym_tasks-pendulum-confirm100.md"),
    ("MountainCarContinuous-v0", "benchmarks/results/tuning/gym_tasks-mountaincar-confirm100.md"),
)
_SEEDS = re.compile(r"Seeds (\d+)\.\.(\d+); per seed .*?, then (\d+) evaluation episodes")
_CHOSEN = re.compile(r"^\| (\S+) \| \*\*chosen: (\S+) (\S+)\*\* \((.*)\) \|")


def learner_verdicts(summary: str) -> list[str]:
    """The learner summary's sentences a newcomer reads first: the best held-out report, each shipped entry's
    pooled line, the rounds whose rule shipped their setting (and how many did not), and the furnished
    room's target with its most recent report (the summary lists every one)."""
    text = summary.splitlines()
    verdicts = [
        line
        for line in text
        if line.startswith("Best held-out") or " over all its held-out room reports " in line
    ]
    rules = [line for line in text if re.match(r"Round \d+'s rule to ship", line)]
    shipped = [line for line in rules if line.endswith(" ships.**")]
    verdicts += shipped
    kept = len(rules) - len(shipped)
    verdicts.append(
        f"The rules of {kept} other rounds kept their setting out of `-conf tuned` (the summary gives each)."
    )
    furnished = next((line for line in text if line.startswith("The furnished room's target")), None)
    if furnished is not None:
        head, _, met = furnished.partition(": met by ")
        reports = re.split(r"(?<=\)); ", met.rstrip(".")) if met else []  # "name (round N, seeds …: …)"
        if reports:
            verdicts.append(f"{head}: met in {len(reports)} report rows, most recently by {reports[-1]}.")
    missed = summary.partition("## The targets not met, and the measured reason")[2]
    names = re.findall(r"^- \*\*(.+?)\*\*", missed, re.MULTILINE)
    if names:
        verdicts.append(
            f"Not met, each with its measured reason in the summary's last section: {', '.join(names)}."
        )
    return verdicts


def confirmation_line(env_id: str, report: Path, link: str) -> str:
    """One confirmation, as the README states it: seeds, episodes, the entry and its verdict, all read
    from the ``tune_gym`` report ``report`` (a ValueError when the report has no verdict for ``env_id``)."""
    text = report.read_text()
    seeds = _SEEDS.search(text)
    verdicts = [m for line in text.splitlines() if (m := _CHOSEN.match(line)) and m.group(1) == env_id]
    if seeds is None or not verdicts:
        raise ValueError(f"{report}: no seeds line or no chosen row for {env_id}")
    first, last, episodes = seeds.groups()
    _, form, name, verdict = verdicts[0].groups()
    verdict = verdict.replace(" on the held-out seeds", "")
    return (
        f"- {env_id}, the tuned entry ({form} {name}) on seeds {first}-{last}, {episodes} evaluation "
        f"episodes each: {verdict} ([{Path(link).name}]({link}))"
    )


INTRO = """## Results: the paper's experiments and SB3 baselines

Every figure and table of the paper's section 4 (with the env's paper reflex, again with the safe
one, and a third time with each learner's settings from our own exploratory phase), and a comparison
with SB3's DQN, PPO, SAC and a residual SAC that learns a correction of the reflex, are regenerated by
one command per suite; the raw per-run CSVs, the PNG plots and a Markdown report with the machine, the
package versions, the seeds and the exact command land in `benchmarks/results/<suite>/`:

```bash
.venv/bin/python -m benchmarks.suites quick       # a few minutes: every experiment in miniature, same code
.venv/bin/python -m benchmarks.suites paper       # section 4, 15 runs each: Table 1, safe reflex, explored
.venv/bin/python -m benchmarks.scripts.paper_explore  # the exploratory phase: the explored column's settings
.venv/bin/python -m benchmarks.suites baselines   # CAQ (Table 1, tuned) vs DQN, PPO, SAC, residual SAC
.venv/bin/python -m benchmarks.suites gym-tasks   # Gymnasium tasks: CAQ, reflex, RL Zoo's SAC/TD3/PPO/DQN
.venv/bin/python -m benchmarks.suites.frozen paper # the same, run from a `git archive` copy of HEAD
.venv/bin/python -m benchmarks.report benchmarks/results/paper   # rebuild plots and report from the CSVs
.venv/bin/python -m benchmarks.report.readme     # rewrite this page's section and the README summary
```

Runs go over a local process pool (`--workers N`, default: the number of cores) or a Ray cluster
(`--ray-address auto|ray://host:port|local`, with the `ray` extra); each run is seeded by its spec, so
both give the same per-seed results (tested in `tests/test_runner.py`). `--resume` keeps the runs
already saved in `<out>/raw/` (restored from the committed CSVs when that folder, which is not
committed, is absent) and runs only the missing ones. Definitions used throughout: *final
performance* is a run's mean over its last 5 training episodes; *learned* means at most 1 failure per
episode over 5 consecutive episodes; p-values are two-sided Welch t-tests (Student's, the paper's test,
is in the reports beside them); IQM and probability of improvement follow rliable (Agarwal et al., 2021).

The paper suite has three columns, each every experiment of section 4 on seeds 0-14: Table 1's settings
with the v1 envs' paper reflex (groups `reflex-room`, `caq-continuous-discounted`, ...), the same with
the env's safe reflex (groups `...-safe`), and the paper reflex with each learner's settings from the
exploratory phase that Table 1 came from, redone in our world (groups `...-explored`):
`benchmarks.scripts.paper_explore` searches each of the four learners over Table 1's
parameters only, with the same 17 trials each (Table 1 and 16 Sobol points) on the training seeds
1000-1002, and keeps the collision-free trial with the most reward per episode while learning (its
docstring is the protocol, committed before it ran; its report is
`benchmarks/results/paper-explore/report.md`, its choices `benchmarks/suites/paper_explored.yml`).
Each column has its own claims table, with the same criteria; the explored column's shows the two
others' verdicts beside its own.

The tables below are copied verbatim from `benchmarks/results/paper/summary.md` and
`benchmarks/results/baselines/summary.md` by `.venv/bin/python -m benchmarks.report.readme`.
"""


def section_text() -> str:
    parts = [INTRO]
    for suite, title in (
        ("paper", "The paper's claims (section 4 and conclusions)"),
        ("baselines", "Against DQN, PPO and SAC"),
        ("gym-tasks", "On standard Gymnasium tasks, against the reflex and RL Zoo's tuned baselines"),
    ):
        path = ROOT / "benchmarks" / "results" / suite / "summary.md"
        if path.exists():
            parts.append(f"### {title}\n\n" + path.read_text().strip() + "\n")
        else:
            parts.append(f"### {title}\n\nNot run yet: `python -m benchmarks.suites {suite}`.\n")
    return "\n".join(parts)


def docs_section_text() -> str:
    """The results section of docs/results.md: the summaries' repository-root links re-rooted there."""
    return re.sub(r"\]\((benchmarks/[^)]+)\)", r"](../\1)", section_text())


def summary_text() -> str:
    """The README's short summary: headline lines of each suite, the tuned choice, the pictures."""
    lines = ["## Results in short", ""]
    paper = ROOT / "benchmarks" / "results" / "paper" / "summary.md"
    baselines = ROOT / "benchmarks" / "results" / "baselines" / "summary.md"
    tuning = ROOT / "benchmarks" / "results" / "tuning" / "report.md"
    gym = ROOT / "benchmarks" / "results" / "gym-tasks" / "summary.md"
    if paper.exists():
        text = paper.read_text()
        lines += [
            "**The paper's experiments** (`benchmarks/results/paper/`: Table 1's settings, the safe reflex, "
            "each learner's explored settings): "
            + " ".join(line.strip() for line in text.splitlines() if HEADLINE.match(line)),
            "",
        ]
    if tuning.exists():
        chosen = [line for line in tuning.read_text().splitlines() if "**(chosen)**" in line]
        if chosen:
            cells = [c.strip() for c in chosen[0].strip("|").split("|")]
            lines += [
                "**Tuned settings before issue 20's round 26** (RL Zoo's optimizer, chosen on held-out"
                " seeds in both rooms, [benchmarks/results/tuning/report.md]"
                "(benchmarks/results/tuning/report.md); the discrete wall-following entries kept them until"
                " round 32),"
                " deployed through the stock `predict` loop after 10,000 steps: in the room"
                f" {cells[2]} failures per episode (reflex in brackets), reward {cells[3]} over the"
                f" reflex's; in the furnished room {cells[5]} failures, reward {cells[6]}; collisions"
                f" {cells[4]} and {cells[7]}. Since round 26 the continuous entries (WallFollowing-v1,"
                " WallFollowingFurnished-v1) are search #70, the reflex's column with the map's"
                " hyperparameters searched again (`benchmarks.scripts.learner_search`; the learner"
                " options' paragraph below and the baselines suite's caq-tuned-26 group); since round 32"
                " the discrete ones too, in discrete mode; since round 34 the continuous ones execute the"
                " best action exactly (κ = 0, without the section-3.2 blend: the caq-tuned-34 group).",
                "",
            ]
    if baselines.exists():
        bullets = [line for line in baselines.read_text().splitlines() if line.startswith("- ")]
        lines += ["**Against DQN, PPO, SAC and residual SAC** (`benchmarks/results/baselines/`):", ""]
        lines += [*bullets, ""]
    learner = ROOT / "benchmarks" / "results" / "learner" / "summary.md"
    if learner.exists():
        lines += [
            "**The learner options beyond the paper** (issue 20's search, each round's protocol fixed before"
            " it ran: [benchmarks/results/learner/summary.md](benchmarks/results/learner/summary.md)): "
            + " ".join(learner_verdicts(learner.read_text())),
            "",
        ]
    if gym.exists():
        bullets = [line for line in gym.read_text().splitlines() if line.startswith("- ")]
        partial = [line for line in gym.read_text().splitlines() if line.startswith("**PARTIAL")]
        lines += [
            "**On Pendulum, MountainCarContinuous, LunarLanderContinuous and CartPole** against the reflex "
            "and RL Zoo's tuned SAC, TD3, PPO, DQN and residual SAC "
            "([benchmarks/results/gym-tasks/report.md](benchmarks/results/gym-tasks/report.md)"
            + (", partial: " + partial[0].split("**")[1].removeprefix("PARTIAL: ") if partial else "")
            + "): (1) CAQ beats its reflex's evaluation return, (2) with fewer safety events while learning "
            "than every baseline, (3) at a tenth of the budget it reaches the best baseline at the full one:",
            "",
            *bullets,
            "",
        ]
    confirmations = [
        confirmation_line(env_id, ROOT / link, link)
        for env_id, link in CONFIRMATIONS
        if (ROOT / link).exists()
    ]
    if confirmations:
        lines += [
            "Claim (1) at the tuned entries' own budget (the suite's full one), checked again on fresh seeds "
            "with as many evaluation episodes as the spread of the starting states needs "
            "(`benchmarks.scripts.tune_gym --no-write --eval-episodes 100`, a protocol fixed before it ran; "
            "[docs/gym-tasks.md](docs/gym-tasks.md) says why):",
            "",
            *confirmations,
            "",
        ]
    for path, alt in PICTURES:
        if (ROOT / path).exists():
            lines += [f"![{alt}]({path})", ""]
    lines += ["Everything else, with the commands that produced it: [docs/results.md](docs/results.md).", ""]
    return "\n".join(lines)


def replace_section(path: Path, marker: str, body: str) -> None:
    text = path.read_text()
    if marker not in text:
        raise ValueError(f"{path} has no {marker!r} line to write under")
    start = text.index(marker) + len(marker)
    nxt = re.search(r"^<!-- section: ", text[start:], flags=re.MULTILINE)
    end = start + nxt.start() if nxt else len(text)
    path.write_text(text[:start] + "\n" + body.rstrip("\n") + "\n\n" + text[end:].lstrip("\n"))


def rewrite(readme: Path = ROOT / "README.md", results: Path = ROOT / "docs" / "results.md") -> None:
    replace_section(results, MARKER, "\n" + docs_section_text())
    replace_section(readme, SUMMARY_MARKER, summary_text())


if __name__ == "__main__":
    rewrite()
    print("rewrote docs/results.md's results section and README.md's summary")
