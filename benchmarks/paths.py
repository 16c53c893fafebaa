"""Where the benchmarks read and write: the repository's root and the committed results."""

from __future__ import annotations

from pathlib import Path

__all__ = ["RESULTS", "ROOT"]

#: The repository's root (the folder holding ``benchmarks/``, ``sb3_cq/`` and ``envs/``).
ROOT = Path(__file__).resolve().parent.parent
#: The committed results: ``benchmarks/results/``.
RESULTS = ROOT / "benchmarks" / "results"
