"""The settings each learner of a column ran with, and where they came from (read from ``specs.json``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from benchmarks.report.text import table

if TYPE_CHECKING:
    from benchmarks.report.paper.core import PaperReport

MODES = ("action_mode", "reward_mode")


def _number(v: object) -> str:
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def settings_section(rep: PaperReport) -> None:
    """One row per learning experiment of the column: its settings beyond the mode flags (the others are
    Table 1's) and their source, as the runs' specs recorded them."""
    rows = []
    for group in rep.paper_groups():
        specs = [s for s in rep.d.specs if s["group"] == group and s["algo"] == "caq"]
        if not specs:
            continue
        kinds = {(repr(s["hyperparams"]), s["hyperparams_source"]) for s in specs}
        hp, source = specs[0]["hyperparams"], specs[0]["hyperparams_source"]
        values = ", ".join(f"{k} {_number(v)}" for k, v in hp.items() if k not in MODES) or "Table 1"
        note = "" if len(kinds) == 1 else f" (the runs differ: {len(kinds)} settings)"
        rows.append([group, values + note, source])
    if rows:
        rep.sections.insert(
            0,
            "## The settings\n\nEach learning experiment's settings beyond its action and reward modes "
            "(everything else is Table 1's), as its runs recorded them.\n\n"
            + table(["experiment", "settings", "from"], rows),
        )
