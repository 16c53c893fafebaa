"""A suite's results on disk: each run saved as it finishes (``raw/<run_id>.json``, for ``--resume``), then
the raw CSVs and JSON that :mod:`benchmarks.report` reads. The per-run JSON is not committed (the CSVs
are): :func:`restore_raw` rebuilds it from the CSVs, so that ``--resume`` on a fresh checkout keeps the
committed runs."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["load_raw", "raw_dir", "restore_raw", "save_raw", "write_results"]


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


def _plain(row: dict[str, Any]) -> dict[str, Any]:
    """A CSV row with Python numbers (numpy's ``.item()``: exact) and ``None`` for its empty cells."""
    out = {}
    for key, value in row.items():
        value = value.item() if hasattr(value, "item") else value
        out[key] = None if isinstance(value, float) and value != value else value  # NaN: an empty cell
    return out


def restore_raw(out: Path) -> int:
    """Write ``raw/<run_id>.json`` for every run in ``out``'s CSVs that has none (a suite committed without
    its per-run JSON), from ``runs.csv``, ``episodes/``, ``evaluation.csv``, ``trajectories.csv`` and
    ``specs.json``, so that :func:`write_results` of the restored runs writes the same CSVs again (empty
    cells come back as ``None``). Returns the number of runs restored."""
    import pandas as pd

    if not (out / "runs.csv").exists():
        return 0
    saved = set(load_raw(out))
    runs = pd.read_csv(out / "runs.csv", dtype={"budget": str}, float_precision="round_trip")
    todo = [r for r in runs.to_dict("records") if r["run_id"] not in saved]
    if not todo:
        return 0
    specs = {s["run_id"]: s for s in json.loads((out / "specs.json").read_text())}
    evaluation = pd.read_csv(out / "evaluation.csv", float_precision="round_trip")
    trajectories = pd.read_csv(out / "trajectories.csv", float_precision="round_trip")
    for row in todo:
        run_id = row["run_id"]
        episodes = out / "episodes" / f"{run_id}.csv"
        result = {
            "summary": _plain(row),
            "episodes": [
                _plain(e) for e in pd.read_csv(episodes, float_precision="round_trip").to_dict("records")
            ]
            if episodes.exists()
            else [],
            "evaluation": [_plain(e) for e in evaluation[evaluation["run_id"] == run_id].to_dict("records")],
            "trajectory": [
                _plain(t) for t in trajectories[trajectories["run_id"] == run_id].to_dict("records")
            ],
            "spec": specs[run_id],
        }
        save_raw(out, result)
    return len(todo)
