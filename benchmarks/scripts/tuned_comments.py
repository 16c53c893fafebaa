"""How each entry of ``-conf tuned`` compares with its reflex and with residual SAC, as comments in the file.

    python -m benchmarks.scripts.tuned_comments

Writes the last part of ``sb3_cq/zoo/hyperparams/caq_tuned.yml`` (YAML comments only; the entries above are
``benchmarks.scripts.tune_caq``'s and ``benchmarks.scripts.tune_gym``'s) from the suites' committed results,
nothing re-run: for the wall-following entries the baselines suite (``benchmarks/results/baselines``, the
room WallFollowing-v1 at the entry's 10,000 steps: IQM evaluation reward per episode over runs of the
``caq-tuned-34`` (the shipped entry), ``reflex`` and ``residual-sac`` groups), for the Gymnasium entries
the gym-tasks suite (``benchmarks/results/gym-tasks/results.csv``: IQM evaluation return of CAQ tuned, the
reflex alone and residual SAC at both of the suite's budgets). A comparison the suites did not run is said to
be missing.
"""

from __future__ import annotations

import csv
import textwrap

from benchmarks import stats
from benchmarks.paths import ROOT
from benchmarks.scripts.ship_search import DISCRETE_ROUND, label, shipped
from benchmarks.scripts.tune_caq import COMPARISON_PART, TUNED_YAML, WALLFOLLOW_PART, read_part, write_part

BASELINES = ROOT / "benchmarks" / "results" / "baselines"
GYM_RESULTS = ROOT / "benchmarks" / "results" / "gym-tasks" / "results.csv"
ROOM = "WallFollowing-v1"
#: the baselines suite's group of the shipped entry: benchmarks.suites.baselines.TUNED_GROUP (a script does
#: not import the suites' layer; tests/test_results.py holds the two equal)
TUNED = "caq-tuned-34"
DISCRETE_ENTRIES = ("WallFollowingDiscrete-v1", "WallFollowingFurnishedDiscrete-v1")


def _verdict(caq: float, reflex: float, residual: float | None) -> str:
    words = ["above its reflex" if caq > reflex else "not above its reflex"]
    if residual is not None:
        words.append("above residual SAC" if caq > residual else "below residual SAC")
    return ", ".join(words)


def room_sentences() -> list[str]:
    """The wall-following entries against the baselines suite's room runs at 10,000 steps."""
    with (BASELINES / "runs.csv").open(newline="") as handle:  # one row per run (the suite's own table)
        runs = [row for row in csv.DictReader(handle) if row["budget"] == "10k"]
    found = []
    for group in (TUNED, "reflex", "residual-sac"):
        rewards = [float(row["eval/reward"]) for row in runs if row["group"] == group]
        found.append((stats.iqm(rewards), len(rewards)))
    (caq, n_caq), (reflex, n_reflex), (residual, n_residual) = found
    return [
        f"{ROOM} (baselines suite, 10,000 steps, IQM evaluation reward per episode): this entry {caq:.2f}"
        f" ({n_caq} runs), the reflex alone {reflex:.2f} ({n_reflex}), residual SAC {residual:.2f}"
        f" ({n_residual}): {_verdict(caq, reflex, residual)} (benchmarks/results/baselines/report.md).",
        "WallFollowingFurnished-v1: the same settings; the baselines suite runs the room alone, so it is not"
        " compared with residual SAC there (benchmarks/results/learner/summary.md compares it with the entry"
        " before it and with its reflex on held-out seeds).",
        _discrete_sentence(),
    ]


def _discrete_sentence() -> str:
    # what the discrete entries hold (ship_search writes them): the shipped trial since round 32, or before
    # that tune_caq's choice; the baselines suite runs CAQ in continuous mode only
    search, number, discrete, _ = shipped(read_part(TUNED_YAML, WALLFOLLOW_PART))
    if discrete:
        return (
            f"{', '.join(DISCRETE_ENTRIES)}: {label(search, number)} in discrete mode since learner_options"
            f" round {DISCRETE_ROUND}; the baselines suite runs CAQ in continuous mode only, so they are not"
            " compared with residual SAC (benchmarks/results/learner/summary.md compares them with the entry"
            " before them and with their reflex on held-out seeds)."
        )
    return (
        f"{', '.join(DISCRETE_ENTRIES)}: the settings before issue 20's round 26 (tune_caq's choice), which"
        " the baselines suite ran as caq-tuned in continuous mode; not compared with residual SAC."
    )


def _at(cells: dict[tuple[str, str], tuple[float, float]], label: str) -> str:
    # "<IQM> at <steps> steps" at each of the suite's budgets the group ran
    found = [f"{cells[label, b][0]:.2f} at {cells[label, b][1]:,.0f} steps" for b in ("tenth", "full")
             if (label, b) in cells]  # fmt: skip
    return " and ".join(found) if found else "not run"


def gym_sentences() -> list[str]:
    """The Gymnasium entries against the gym-tasks suite, at both of its budgets."""
    with GYM_RESULTS.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    sentences = []
    for task in dict.fromkeys(row["task"] for row in rows):
        cells = {
            (row["label"], row["budget"]): (float(row["eval_return_iqm"]), float(row["steps"]))
            for row in rows
            if row["task"] == task and row["eval_return_iqm"]
        }

        full, reflex = cells.get(("CAQ tuned", "full")), cells.get(("reflex alone", "full"))
        residual = cells.get(("residual SAC", "full"))
        verdict = "not measured"
        if full and reflex:
            verdict = _verdict(full[0], reflex[0], residual[0] if residual else None)
            verdict += "" if residual else ", residual SAC not run there"
        sentences.append(
            f"{task} (gym-tasks suite, IQM evaluation return): this entry {_at(cells, 'CAQ tuned')};"
            f" the reflex alone {_at(cells, 'reflex alone')}; residual SAC {_at(cells, 'residual SAC')}:"
            f" at the full budget {verdict} (benchmarks/results/gym-tasks/report.md)."
        )
    return sentences


def comments() -> str:
    """The part's text: a heading, then one comment per entry (or group of entries), wrapped."""
    head = (
        "Written by `python -m benchmarks.scripts.tuned_comments` from the suites' committed results (nothing"
        " re-run): each entry above against its reflex alone and residual SAC on the same task."
    )
    lines = []
    for sentence in [head, *room_sentences(), *gym_sentences()]:
        lines += ["# " + line for line in textwrap.wrap(sentence, width=106, break_on_hyphens=False)]
    return "\n".join(lines)


def main() -> int:
    text = comments()
    write_part(TUNED_YAML, COMPARISON_PART, text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
