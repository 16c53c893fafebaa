"""One column of the paper's report (paper reflex, or the same experiments with the safe reflex): the
groups it reads, the claims and sections its builders add, and the assembled text."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from benchmarks.report.comparison import Claim
from benchmarks.report.data import METRICS, WINDOW, Data
from benchmarks.report.paper.discussion import discussion_section
from benchmarks.report.paper.figures import figures, reflex_table, trajectories
from benchmarks.report.paper.reflex_claims import claims_vs_reflex
from benchmarks.report.paper.retraining import retraining
from benchmarks.report.paper.safety import evaluation, safety_and_map
from benchmarks.report.paper.settings import settings_section
from benchmarks.report.text import table
from benchmarks.suites.paper import VARIANTS, variant_group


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

    def claims_table(self, others: Sequence[tuple[str, dict[tuple[str, str], str]]] = ()) -> str:
        """The claims table; with ``others`` ((column name, claim -> verdict) of other columns), their
        verdicts beside this one's."""
        head = ["where", "claim", "measured", "p", "verdict"]
        head += [f"verdict, {name}" for name, _ in others] + ["criterion"]
        rows = [
            [
                c.source,
                c.claim,
                c.measured,
                c.p,
                f"**{c.holds}**",
                *(verdicts.get((c.source, c.claim), "n/a") for _, verdicts in others),
                c.criterion,
            ]
            for c in self.claims
        ]
        return table(head, rows)

    def verdicts(self) -> dict[tuple[str, str], str]:
        """claim -> verdict, once :meth:`build` has run."""
        return {(c.source, c.claim): c.holds for c in self.claims}

    def build(
        self, others: Sequence[tuple[PaperReport, str]] = (), settings: bool = False
    ) -> tuple[str, str]:
        """(report body, README summary). ``others``: reports built before, each with its column's name,
        whose verdicts are shown beside this one's (the safe reflex's table shows the paper reflex's);
        ``settings``: a section with each experiment's settings and where they came from."""
        beside = [(name, other.verdicts()) for other, name in others if other.claims]
        if self.n_ep == 0:
            return "", ""
        if settings:
            settings_section(self)
        reflex_table(self)
        figures(self)
        trajectories(self)
        retraining(self)
        safety_and_map(self)
        evaluation(self)
        # the paper's central claim first, after the reflex-only reference row: the learner beats its reflex
        self.claims[1:1] = claims_vs_reflex(self)
        held = sum(c.holds == "holds" for c in self.claims)
        tested = sum(c.holds in ("holds", "does not hold") for c in self.claims)
        tag = f", {self.label}" if self.label else ""
        claims = (
            f"## Claims of section 4 and the conclusions{tag}\n\n{held} of {tested} tested claims hold. "
            "p: two-sided Welch t-test unless the criterion names another test; each criterion was written "
            "from the wording of the claim before any full-size result existed, and not changed after.\n\n"
            + self.claims_table(beside)
        )
        discussion = discussion_section(self)
        sections = self.sections
        if self.label:  # the same headings as the paper reflex's, told apart
            discussion = discussion.replace("\n", f" ({self.label})\n", 1)
            sections = [sec.replace("\n", f" ({self.label})\n", 1) for sec in sections]
        title = f"# The same experiments{tag}" if self.label else "# Reproduction of the paper (section 4)"
        body = title + "\n\n" + claims + "\n\n" + discussion + "\n\n" + "\n\n".join(sections)
        short = f"{held} of {tested} tested claims of the paper hold{tag}.\n\n" + table(
            ["where", "claim", "measured", "verdict", *(f"verdict, {name}" for name, _ in beside)],
            [
                [
                    c.source,
                    c.claim,
                    c.measured,
                    c.holds,
                    *(v.get((c.source, c.claim), "n/a") for _, v in beside),
                ]
                for c in self.claims
            ],
        )
        return body, short
