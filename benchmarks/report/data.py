"""The suite's raw results, loaded (``runs.csv``, ``episodes/*.csv``, ``evaluation.csv``,
``trajectories.csv``, ``meta.json``, ``specs.json``), and the names the report's sections share."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from benchmarks.suites.baselines import SEARCH_70_GROUP, TUNED_GROUP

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
BASELINE_GROUPS = (
    "caq", "caq-tuned", "caq-tuned-26", "caq-tuned-34", "dqn", "ppo", "sac", "residual-sac", "reflex"
)  # fmt: skip
#: The group of the shipped ``-conf tuned`` entry (``benchmarks.suites.baselines.TUNED_GROUP``): search #70
#: with κ = 0 since issue 20's round 34; ``caq-tuned-26`` holds search #70's runs (rounds 26-34),
#: ``caq-tuned`` those of the entry before it.
TUNED = TUNED_GROUP
#: CAQ's groups there, each compared with every other group.
CAQ_GROUPS = {
    "caq": "CAQ",
    "caq-tuned": "CAQ tuned before round 26",
    SEARCH_70_GROUP: "CAQ tuned rounds 26-34",
    TUNED: "CAQ tuned",
}
#: The learners CAQ is measured against (the moonshot's "best baseline" is one of them).
PEER_GROUPS = ("dqn", "ppo", "sac", "residual-sac")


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
