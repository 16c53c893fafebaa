"""Per-run windows, two-sample comparisons, and the claims they decide."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from benchmarks import stats as st
from benchmarks.report.data import LOWER_IS_BETTER, WINDOW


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
