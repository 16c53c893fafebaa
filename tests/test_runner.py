"""benchmarks/runner/: the recorder, the run spec, and a tiny suite through the local process pool and
through a local Ray instance (same per-seed data), written and reported."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.runner.recorder import EpisodeRecorder
from benchmarks.runner.specs import Phase, RunSpec

# ------------------------------------------------------------------------------------------------
# the recorder (no env needed)
# ------------------------------------------------------------------------------------------------


def _info(failures, collisions, steer, pose=(0.0, 0.0, 0.0)):
    return {"failures": failures, "collisions": collisions, "steer_total_deg": steer, "pose": pose}


def test_recorder_two_envs_and_units():
    units = iter([10, 12, 15])
    rec = EpisodeRecorder(2, "room", keep_trajectory=True)
    rec.n_units = lambda: next(units)
    rec.start()  # 10 units at the start
    rec.step(np.array([0.1, -3.0]), np.array([False, False]), [_info(0, 0, 5.0), _info(1, 0, 15.0)], 2)
    rec.step(
        np.array([0.1, 0.0]),
        np.array([False, True]),
        [_info(0, 0, 5.0, (1.0, 2.0, 0.5)), _info(1, 0, 30.0)],
        4,
    )
    rec.step(np.array([-3.0, 0.1]), np.array([True, False]), [_info(1, 0, 20.0), _info(0, 0, 0.0)], 6)
    first, second = rec.episodes
    assert (first["env_index"], first["failures"], first["steer"], first["steps"]) == (1, 1, 30.0, 4)
    assert first["reward"] == pytest.approx(-3.0)
    assert first["units_created"] == 2  # 12 - 10
    assert (second["env_index"], second["failures"], second["reward"]) == (0, 1, pytest.approx(-2.8))
    assert second["units_created"] == 5  # 15 - 10: env 0's episode started with 10 units
    assert len(rec.last_trajectory) == 3 and rec.last_trajectory[1] == (1.0, 2.0, 0.5)
    assert rec.last_failures == [False, False, False]  # no info["failure"]: none


def test_recorder_flags_the_failure_steps_of_the_trajectory():
    rec = EpisodeRecorder(1, "room", keep_trajectory=True)
    rec.start()
    for t, failed in enumerate([False, True, False, True]):
        info = {**_info(0, 0, 0.0, (float(t), 0.0, 0.0)), "failure": failed}
        rec.step(np.array([0.0]), np.array([t == 3]), [info], t + 1)
    assert rec.last_failures == [False, True, False, True]
    assert [
        pose[0] for pose, failed in zip(rec.last_trajectory, rec.last_failures, strict=True) if failed
    ] == [1, 3]


def test_recorder_learned_needs_min_steps():
    rec = EpisodeRecorder(1, "room")
    for k in range(5):
        rec.step(np.array([0.0]), np.array([True]), [_info(0, 0, 0.0)], 250 * (k + 1))
    assert rec.learned(min_steps=0, phase_steps=1250)
    assert not rec.learned(min_steps=2000, phase_steps=1250)


def test_run_spec_validation():
    with pytest.raises(ValueError, match="unknown algorithm"):
        RunSpec("a2c", "g", 0, (Phase("WallFollowing-v1", 10),))
    with pytest.raises(ValueError, match="no learning phase"):
        RunSpec("caq", "g", 0, ())
    with pytest.raises(ValueError, match="positive step budget"):
        RunSpec("caq", "g", 0, (Phase("WallFollowing-v1", 0),))


# ------------------------------------------------------------------------------------------------
# a tiny suite through the local process pool and through a local Ray instance
# ------------------------------------------------------------------------------------------------

#: What may differ between two executions of one spec: timings, the worker's process id, and the
#: source hash (other engineers edit the shared tree between the two executions of this test).
TIMING_KEYS = (
    "wall_time", "learn_seconds", "run_seconds", "steps_per_second", "wall_to_learned", "pid", "code_version",
)  # fmt: skip


def _tiny_specs():
    caq = (("action_mode", "continuous"), ("reward_mode", "discounted"))
    room, furnished = (
        Phase("WallFollowing-v1", 500, name="room"),
        Phase("WallFollowingFurnished-v1", 500, name="furnished"),
    )
    dqn = (("learning_starts", 100), ("policy_kwargs", "dict(net_arch=[16])"))
    return [
        RunSpec(
            "caq",
            "caq",
            0,
            (room, furnished),
            hyperparams=caq,
            eval_episodes=1,
            record_trajectory=True,
            budget="tiny",
        ),
        RunSpec("caq", "caq", 1, (room,), hyperparams=caq, eval_episodes=1, budget="tiny"),
        RunSpec(
            "reflex",
            "reflex-furnished",
            0,
            (Phase("WallFollowingFurnished-v1", 250, name="furnished"),),
            eval_episodes=0,
        ),
        RunSpec(
            "dqn",
            "dqn",
            0,
            (Phase("WallFollowingDiscrete-v1", 300, name="room"),),
            hyperparams=dqn,
            eval_episodes=1,
            budget="tiny",
        ),
        RunSpec(
            "residual_sac",
            "residual-sac",
            0,
            (Phase("WallFollowing-v1", 300, name="room"),),
            hyperparams=(("learning_starts", 100), ("policy_kwargs", "dict(net_arch=[16])")),
            eval_episodes=1,
            budget="tiny",
        ),
        RunSpec(
            "reflex",
            "reflex-room-safe",
            0,
            (Phase("WallFollowing-v1", 250, name="room", env_kwargs=(("reflex", "safe"),)),),
            eval_episodes=1,
        ),
    ]


def _strip_timing(result):
    out = {}
    for key in ("summary", "episodes", "evaluation", "trajectory"):
        value = result[key]
        rows = [value] if isinstance(value, dict) else value
        out[key] = [
            {k: _nan_free(v) for k, v in row.items() if not any(k.endswith(t) for t in TIMING_KEYS)}
            for row in rows
        ]
    return out


def _nan_free(v):
    return "NaN" if isinstance(v, float) and np.isnan(v) else v


def _by_id(results):
    return {r["summary"]["run_id"]: _strip_timing(r) for r in results}


@pytest.mark.slow
def test_tiny_suite_pool_ray_and_report(tmp_path):
    """One test, so that the tiny suite runs once per test session even under pytest-xdist."""
    from benchmarks.runner.pool import run_local

    pool_results = run_local(_tiny_specs(), workers=2, progress=False)
    _check_records(pool_results)
    _check_report(pool_results, tmp_path)
    _check_same_as_ray(pool_results)


def _check_records(pool_results):
    by_id = {r["summary"]["run_id"]: r for r in pool_results}
    assert set(by_id) == {s.run_id for s in _tiny_specs()}
    two_phase = by_id["caq-tiny-s0"]
    assert [e["phase"] for e in two_phase["episodes"]] == ["room", "room", "furnished", "furnished"]
    assert two_phase["summary"]["room/steps"] == 500 and two_phase["summary"]["furnished/steps"] == 500
    assert two_phase["summary"]["n_units"] > 0 and np.isfinite(two_phase["summary"]["mean_degree"])
    assert len(two_phase["trajectory"]) == 250  # the last training episode's poses
    # each pose flags its failure step: as many as the episode's failures
    failures = sum(row["failure"] for row in two_phase["trajectory"])
    assert failures == two_phase["episodes"][-1]["failures"]
    assert sum(e["units_created"] for e in two_phase["episodes"]) == two_phase["summary"]["n_units"]
    assert len(by_id["dqn-tiny-s0"]["evaluation"]) == 1
    assert np.isnan(by_id["reflex-furnished-s0"]["episodes"][0]["units_created"])
    residual = by_id["residual-sac-tiny-s0"]
    assert residual["summary"]["algo"] == "residual_sac" and residual["summary"]["room/steps"] == 300
    assert len(residual["evaluation"]) == 1 and residual["spec"]["extra"] == {}
    # the safe reflex reached the training and the evaluation envs
    safe = by_id["reflex-room-safe-s0"]
    assert safe["spec"]["phases"][0]["env_kwargs"] == (("reflex", "safe"),)
    assert safe["evaluation"][0]["failures"] <= 2  # the paper reflex fails ~7.6 times per episode


def _check_same_as_ray(pool_results):
    from benchmarks.runner.pool import run_ray

    ray_results = run_ray(
        _tiny_specs(), address="local", workers=1, progress=False
    )  # 1 CPU: other process layout
    assert _by_id(ray_results) == _by_id(pool_results)
    # and the seeds matter: two seeds of one setting differ
    a, b = _by_id(pool_results)["caq-tiny-s0"], _by_id(pool_results)["caq-tiny-s1"]
    assert a["episodes"][:2] != b["episodes"][:2]


def _check_report(pool_results, tmp_path):
    from benchmarks.report import build_report, load
    from benchmarks.runner.machine import machine_info
    from benchmarks.runner.store import write_results

    meta = {
        **machine_info(),
        "suite": "tiny",
        "command": "pytest",
        "backend": "pool",
        "n_runs": 6,
        "n_planned": 7,
        "missing_runs": ["sac-tiny-s0"],
        "started_utc": "t0",
        "finished_utc": "t1",
        "wall_seconds": 1.0,
    }
    write_results(tmp_path, pool_results, meta)
    assert sorted(p.name for p in (tmp_path / "episodes").glob("*.csv")) == sorted(
        f"{s.run_id}.csv" for s in _tiny_specs()
    )
    data = load(tmp_path)
    assert data.curves("caq", "failures", phase="room", budget="tiny").shape == (2, 2)
    report = build_report(tmp_path).read_text()
    assert "PARTIAL: 6 of 7 planned runs" in report and "sac-tiny-s0" in report
    assert "## Budget tiny" in report and "CAQ vs dqn" in report and "CAQ vs residual-sac" in report
    assert "| residual-sac | residual_sac | WallFollowing-v1 |" in report  # its settings row
    for metric in ("failures", "reward", "steer", "collisions"):
        assert (tmp_path / f"baselines-tiny-{metric}.png").stat().st_size > 1000
    assert (tmp_path / "summary.md").read_text().startswith("From [")
