"""The wallfollow commands of the README run: the reflex demo and the two environment benchmarks."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str, cwd: Path) -> str:
    # the benchmark scripts are modules of the repository's benchmarks package (not installed)
    path = os.pathsep.join(filter(None, (str(ROOT), os.environ.get("PYTHONPATH"))))
    env = {**os.environ, "PYTHONPATH": path}
    result = subprocess.run(
        [sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=1800
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout


def test_reflex_demo_prints_metrics_and_writes_a_picture(tmp_path):
    out = run("-m", "wallfollow.demo", "--episodes", "2", "--env", "WallFollowingFurnished-v1", cwd=tmp_path)
    lines = out.splitlines()
    assert "reflex-only" in lines[0]
    rows = [line.split() for line in lines[2:4]]
    assert [r[0] for r in rows] == ["0", "1"]  # seeds
    assert all(r[4] == "0" for r in rows)  # no collision
    picture = tmp_path / "demo_output" / "wallfollow_reflex.png"
    assert str(picture) in lines[-1]
    image = iio.imread(picture)
    assert image.ndim == 3 and image.shape[2] == 3 and image.std() > 0


def test_env_speed_benchmark_runs(tmp_path):
    out = run(
        "-m",
        "benchmarks.scripts.env_speed",
        "--steps",
        "300",
        "--repeats",
        "1",
        "--no-cold",
        cwd=tmp_path,
    )
    assert "| grid |" in out and "| ideal |" in out and "x ideal sensing" in out


def test_reflex_baseline_benchmark_runs(tmp_path):
    target = tmp_path / "baseline.md"
    out = run(
        "-m", "benchmarks.scripts.reflex_baseline", "--episodes", "2", "--out", str(target), cwd=tmp_path
    )
    assert target.read_text() == out.rstrip("\n") + "\n"
    assert out.count("| WallFollowing") == 8  # 2 reflexes x 2 rooms x 2 sensing modes
