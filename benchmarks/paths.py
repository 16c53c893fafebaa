"""Where the benchmarks read and write: the repository's root and the committed results."""

from __future__ import annotations

from pathlib import Path

__all__ = ["RESULTS", "ROOT", "git_revision"]

#: The repository's root (the folder holding ``benchmarks/``, ``sb3_cq/`` and ``envs/``).
ROOT = Path(__file__).resolve().parent.parent
#: The committed results: ``benchmarks/results/``.
RESULTS = ROOT / "benchmarks" / "results"


def git_revision() -> str:
    """The checkout's short commit, with the changed .py files that a figure may depend on (or "unknown")."""
    import subprocess

    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True, text=True
        ).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    changed = [path for path in dirty[1::2] if path.endswith(".py")]
    return head + (f" with uncommitted changes to {', '.join(changed)}" if changed else "")
