"""The machine, the package versions and the code version a suite ran with, for the report's header."""

from __future__ import annotations

import os
from typing import Any

from benchmarks.paths import ROOT

__all__ = ["machine_info"]


def machine_info() -> dict[str, Any]:
    """The machine, the package versions and the code version, for the report's header."""
    import importlib.metadata as md
    import platform
    import subprocess

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), cpu)
    except OSError:
        pass
    versions = {}
    for pkg in (
        "sb3-cq",
        "stable-baselines3",
        "gymnasium",
        "torch",
        "numpy",
        "numba",
        "rl_zoo3",
        "ray",
        "rliable",
        "scipy",
        "pandas",
        "matplotlib",
    ):
        try:
            versions[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            versions[pkg] = "not installed"

    def git(*args: str) -> str:
        try:
            return subprocess.run(
                ["git", *args], cwd=ROOT, capture_output=True, text=True, check=False
            ).stdout
        except OSError:
            return ""

    try:
        import psutil

        ram = f"{psutil.virtual_memory().total / 2**30:.1f} GiB"
    except ImportError:
        ram = "unknown"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "ram": ram,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "versions": versions,
        # A run from an exported snapshot (git archive: no .git) names its commit in BENCH_CODE_COMMIT.
        "git_commit": os.environ.get("BENCH_CODE_COMMIT") or git("rev-parse", "HEAD").strip(),
        "git_dirty_paths": [
            ln[3:]
            for ln in git("status", "--porcelain").splitlines()
            if not ln[3:].startswith("benchmarks/results")
        ][:20],
        "loadavg_at_start": list(os.getloadavg()),
    }
