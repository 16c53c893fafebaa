"""A suite's results on disk: each run saved as it finishes (``raw/<run_id>.json``, for ``--resume``), then
the raw CSVs and JSON that :mod:`benchmarks.report` reads."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["load_raw", "raw_dir", "save_raw", "write_results"]


def write_results(out: Path, results: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    """Raw data only (CSVs and JSON); everything derived is made from these by benchmarks.report."""
    import pandas as pd

    out.mkdir(parents=True, exist_ok=True)
    episodes_dir = out / "episodes"
    episodes_dir.mkdir(exist_ok=True)
    for stale in episodes_dir.glob("*.csv"):
        stale.unlink()
    results = sorted(results, key=lambda r: r["summary"]["run_id"])
    pd.DataFrame([r["summary"] for r in results]).to_csv(out / "runs.csv", index=False)
    for r in results:
        pd.DataFrame(r["episodes"]).to_csv(episodes_dir / f"{r['summary']['run_id']}.csv", index=False)
    _concat_csv(
        out / "evaluation.csv",
        (r["evaluation"] for r in results),
        ["run_id", "eval_episode", "eval_seed", "failures", "reward", "steer", "collisions"],
        from_rows=True,
    )
    # poses to 0.1 mm and 1e-4 rad: plenty for drawing, half the file; failure: 1 on a failure step
    _concat_csv(
        out / "trajectories.csv",
        (r["trajectory"] for r in results),
        ["run_id", "t", "x", "y", "heading", "failure"],
        float_format="%.4f",
    )
    with (out / "specs.json").open("w") as fh:
        json.dump([r["spec"] for r in results], fh, indent=1, default=str)
    with (out / "meta.json").open("w") as fh:
        json.dump(meta, fh, indent=1, default=str)


def _concat_csv(
    path: Path,
    chunks: Iterable[list[dict[str, Any]]],
    columns: list[str],
    float_format: str | None = None,
    from_rows: bool = False,
) -> None:
    """The rows of every chunk as one CSV with ``columns`` (with ``from_rows``, the rows' own keys when
    there are rows: a Gymnasium task's evaluation records its safety counts, not the robot's failures)."""
    import pandas as pd

    rows = [row for chunk in chunks for row in chunk]
    if from_rows and rows:
        columns = list(dict.fromkeys(k for row in rows for k in row))
    pd.DataFrame(rows, columns=columns).to_csv(path, index=False, float_format=float_format)


def raw_dir(out: Path) -> Path:
    return out / "raw"


def save_raw(out: Path, result: dict[str, Any]) -> None:
    """Each finished run is saved at once (``raw/<run_id>.json``), so a suite stopped early loses nothing."""
    raw = raw_dir(out)
    raw.mkdir(parents=True, exist_ok=True)
    tmp = raw / f".{result['summary']['run_id']}.json.tmp"
    tmp.write_text(json.dumps(result, default=float))
    tmp.replace(raw / f"{result['summary']['run_id']}.json")


def load_raw(out: Path) -> dict[str, dict[str, Any]]:
    raw = raw_dir(out)
    return {p.stem: json.loads(p.read_text()) for p in sorted(raw.glob("*.json"))} if raw.exists() else {}
