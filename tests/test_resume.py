"""--resume on a suite committed without its per-run JSON: the runs are restored from the CSVs
(benchmarks.runner.store.restore_raw), written back unchanged, and not run again."""

from __future__ import annotations

import json
from pathlib import Path

from benchmarks.runner.specs import Phase, RunSpec, spec_to_dict
from benchmarks.runner.store import load_raw, raw_dir, restore_raw, write_results


def _spec(seed: int) -> RunSpec:
    return RunSpec("caq", "caq-x", seed, (Phase("WallFollowing-v1", 500, name="room"),), eval_episodes=1)


def _result(seed: int) -> dict:
    spec = _spec(seed)
    rid = spec.run_id
    return {
        "summary": {
            "run_id": rid,
            "algo": "caq",
            "group": "caq-x",
            "budget": "",
            "seed": seed,
            "learn_seconds": 0.1 + 0.2,  # 0.30000000000000004: needs an exact round trip
            "n_units": 12.0,
            "room/steps_to_learned": None,
            "eval/reward": -21.099999999999962,
        },
        "episodes": [
            {"run_id": rid, "phase": "room", "episode": k, "failures": k, "reward": -14.999999731779099 + k}
            | {"units_created": float("nan") if k else 3.0}
            for k in range(2)
        ],
        "evaluation": [{"run_id": rid, "eval_episode": 0, "eval_seed": 7, "failures": 1, "reward": 0.1 / 3}],
        "trajectory": [{"run_id": rid, "t": 0, "x": 5.1479, "y": 1.3626, "heading": -1.3017}],
        "spec": spec_to_dict(spec),
    }


def _files(out: Path) -> dict[str, str]:
    return {str(p.relative_to(out)): p.read_text() for p in sorted(out.rglob("*.*")) if "raw" not in p.parts}


def test_restored_runs_write_the_same_csvs_again(tmp_path: Path) -> None:
    first, second = tmp_path / "a", tmp_path / "b"
    results = [_result(0), _result(1)]
    write_results(first, results, {"suite": "x"})
    assert not raw_dir(first).exists()
    assert restore_raw(first) == 2 and restore_raw(first) == 0  # only the runs without a JSON
    restored = load_raw(first)
    assert restored["caq-x-s0"]["summary"]["learn_seconds"] == 0.1 + 0.2
    assert restored["caq-x-s1"]["spec"] == json.loads(json.dumps(_result(1)["spec"]))
    write_results(second, list(restored.values()), {"suite": "x"})
    assert _files(second) == _files(first)


def test_resume_keeps_the_committed_runs_and_runs_nothing_again(tmp_path: Path) -> None:
    from benchmarks.suites.run import run_suite

    write_results(tmp_path, [_result(0), _result(1)], {"suite": "x", "started_utc": "t0"})
    before = _files(tmp_path)["runs.csv"]
    run_suite("x", specs=[_spec(0), _spec(1)], out=tmp_path, resume=True, report=False, progress=False)
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["sessions"][-1]["runs_executed"] == 0 and meta["n_runs"] == 2
    assert _files(tmp_path)["runs.csv"] == before
