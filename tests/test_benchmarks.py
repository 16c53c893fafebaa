"""The benchmark machinery: statistics against hand/scipy values, the learned criterion, the recorder,
and a tiny suite through the local process pool and through a local Ray instance (same per-seed data)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as sps

from benchmarks import stats as st
from benchmarks.runner.recorder import EpisodeRecorder
from benchmarks.runner.specs import Phase, RunSpec

# ------------------------------------------------------------------------------------------------
# t-tests
# ------------------------------------------------------------------------------------------------

A = [1.0, 2.0, 3.0, 4.0]
B = [2.0, 4.0, 6.0, 8.0, 10.0]


def test_student_by_hand():
    # means 2.5 and 6; variances 5/3 and 10; pooled = (3 * 5/3 + 4 * 10) / 7 = 45/7
    pooled = 45 / 7
    t = (2.5 - 6.0) / np.sqrt(pooled * (1 / 4 + 1 / 5))
    res = st.student_t(A, B)
    assert res.statistic == pytest.approx(t)
    assert res.df == 7
    assert res.p_value == pytest.approx(2 * sps.t.sf(abs(t), 7))


def test_welch_by_hand():
    va, vb = (5 / 3) / 4, 10 / 5
    t = (2.5 - 6.0) / np.sqrt(va + vb)
    df = (va + vb) ** 2 / (va**2 / 3 + vb**2 / 4)
    res = st.welch_t(A, B)
    assert res.statistic == pytest.approx(t)
    assert res.df == pytest.approx(df)
    assert res.p_value == pytest.approx(2 * sps.t.sf(abs(t), df))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("equal_var", [True, False])
def test_t_tests_match_scipy(seed, equal_var):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(0, 1, 15), rng.normal(0.5, 2, 9)
    ours = (st.student_t if equal_var else st.welch_t)(a, b)
    ref = sps.ttest_ind(a, b, equal_var=equal_var)
    assert ours.statistic == pytest.approx(ref.statistic)
    assert ours.p_value == pytest.approx(ref.pvalue)


def test_t_test_constant_samples():
    assert st.welch_t([1, 1, 1], [1, 1]).p_value == 1.0
    assert st.student_t([1, 1, 1], [2, 2]).p_value == 0.0


@pytest.mark.parametrize(
    ("a", "message"), [([1.0], "at least 2"), ([1.0, np.nan], "non-finite"), ([], "at least 2")]
)
def test_t_test_bad_input(a, message):
    with pytest.raises(ValueError, match=message):
        st.welch_t(a, [1.0, 2.0])
    with pytest.raises(ValueError, match=message):
        st.student_t([1.0, 2.0], a)


# ------------------------------------------------------------------------------------------------
# Holm
# ------------------------------------------------------------------------------------------------


def test_holm_by_hand():
    # sorted 0.01, 0.02, 0.03, 0.5 -> x4, x3, x2, x1 = 0.04, 0.06, 0.06, 0.5 (monotone), back in order
    p = [0.03, 0.01, 0.5, 0.02]
    np.testing.assert_allclose(st.holm(p), [0.06, 0.04, 0.5, 0.06])


def test_holm_monotone_and_capped():
    p = [0.5, 0.4, 0.3]  # x1, x2, x3 = 0.5, 0.8, 0.9 sorted ascending: 0.3*3=0.9, 0.4*2=0.8 -> 0.9, 0.5
    np.testing.assert_allclose(st.holm(p), [0.9, 0.9, 0.9])
    np.testing.assert_allclose(st.holm([0.6, 0.7]), [1.0, 1.0])


@pytest.mark.parametrize("bad", [[1.5], [-0.1, 0.2], [np.nan]])
def test_holm_bad_input(bad):
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        st.holm(bad)


# ------------------------------------------------------------------------------------------------
# IQM, bootstrap CI, probability of improvement
# ------------------------------------------------------------------------------------------------


def test_iqm_by_hand():
    # sorted -50, 1, 2, 3, 4, 5, 6, 100: trim 2 on each side -> mean of 2, 3, 4, 5
    assert st.iqm([100, 1, 2, 3, 4, 5, 6, -50]) == pytest.approx(3.5)


def test_iqm_ci_contains_point_and_is_reproducible():
    rng = np.random.default_rng(0)
    x = rng.normal(10, 1, 20)
    v, lo, hi = st.iqm_ci(x, reps=500, seed=3)
    assert lo < v < hi
    assert v == pytest.approx(sps.trim_mean(x, 0.25))
    assert st.iqm_ci(x, reps=500, seed=3) == (v, lo, hi)
    assert hi - lo < 2.0  # an IQM of 20 N(10, 1) values is known to well within ±1


def test_probability_of_improvement_by_hand():
    x, y = [3, 4], [1, 3, 5]
    # pairs (x > y: 1, tie: 0.5): 3 vs 1,3,5 -> 1 + .5 + 0; 4 vs 1,3,5 -> 1 + 1 + 0 ; total 3.5 / 6
    assert st.probability_of_improvement(x, y) == pytest.approx(3.5 / 6)
    assert st.probability_of_improvement(x, y, higher_is_better=False) == pytest.approx(1 - 3.5 / 6)
    assert st.probability_of_improvement([1, 2], [1, 2]) == 0.5


def test_poi_ci_brackets_point():
    p, lo, hi = st.poi_ci([5, 6, 7, 8], [1, 2, 3, 6.5], reps=300)
    assert p == pytest.approx(st.probability_of_improvement([5, 6, 7, 8], [1, 2, 3, 6.5]))
    assert lo <= p <= hi <= 1.0


# ------------------------------------------------------------------------------------------------
# bands, learned criterion, slopes
# ------------------------------------------------------------------------------------------------


def test_mean_band_by_hand():
    curves = np.array([[1.0, 2.0], [3.0, 2.0], [5.0, 2.0]])
    mean, lo, hi = st.mean_band(curves)
    np.testing.assert_allclose(mean, [3.0, 2.0])
    half = sps.t.ppf(0.975, 2) * 2.0 / np.sqrt(3)
    np.testing.assert_allclose(hi - mean, [half, 0.0])
    np.testing.assert_allclose(mean - lo, [half, 0.0])


def test_mean_band_nan_padding():
    curves = np.array([[1.0, 2.0, 9.0], [3.0, 4.0, np.nan]])
    mean, lo, hi = st.mean_band(curves)
    np.testing.assert_allclose(mean, [2.0, 3.0, 9.0])
    assert lo[2] == hi[2] == 9.0  # one run only: no band


@pytest.mark.parametrize(
    ("failures", "expected"),
    [
        ([3, 1, 0, 1, 1, 0, 5], 1500.0),  # episodes 2-6 (1-based) all <= 1: learned at the end of episode 6
        ([0, 0, 0, 0, 2, 0, 0, 0, 0, 0], 2500.0),  # a failure resets the window
        ([2, 2, 2, 2, 2, 2], np.nan),
        ([0, 0, 0, 0], np.nan),  # fewer than 5 episodes
    ],
)
def test_steps_to_learned(failures, expected):
    steps = 250.0 * (np.arange(len(failures)) + 1)
    got = st.steps_to_learned(failures, steps)
    if np.isnan(expected):
        assert np.isnan(got)
    else:
        assert got == expected


def test_steps_to_learned_bad_input():
    with pytest.raises(ValueError, match="shape"):
        st.steps_to_learned([0, 1], [250])
    with pytest.raises(ValueError, match="window"):
        st.steps_to_learned([0], [250], window=0)


def test_slope_test():
    x = np.arange(10)
    rng = np.random.default_rng(1)
    falling = np.array([100 - 3 * x + rng.normal(0, 1, 10) for _ in range(8)])
    slope, p = st.slope_test(falling)
    assert slope == pytest.approx(-3, abs=0.3)
    assert p < 1e-6
    flat = rng.normal(0, 1, (8, 10))
    assert st.slope_test(flat)[1] > 0.01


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


@pytest.mark.parametrize("seed", [0, 1])
def test_poi_vectorised_statistic_matches_rliable(seed):
    rng = np.random.default_rng(seed)
    x, y = rng.integers(0, 5, 15).astype(float), rng.integers(0, 5, 5).astype(float)  # with ties
    assert st._poi_stat(x, y) == pytest.approx(st.probability_of_improvement(x, y))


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


def test_readme_rewrites_only_the_results_section_and_the_summary(tmp_path):
    from benchmarks.report import readme

    page, front = tmp_path / "results.md", tmp_path / "README.md"
    page.write_text(
        "# x\n\n<!-- section: zoo -->\nzoo text\n\n<!-- section: results -->\nOLD-CONTENT-42\n\n"
        "<!-- section: reliability -->\nkept\n"
    )
    front.write_text("# y\n\n<!-- section: summary -->\nOLD-SUMMARY-7\n\n<!-- section: docs -->\nlinks\n")
    readme.rewrite(front, page)
    text, head = page.read_text(), front.read_text()
    assert "zoo text" in text and text.endswith("<!-- section: reliability -->\nkept\n")
    assert "OLD-CONTENT-42" not in text and "python -m benchmarks.suites paper" in text
    assert "](../benchmarks/results/" in text  # links re-rooted for docs/
    assert "OLD-SUMMARY-7" not in head and head.endswith("<!-- section: docs -->\nlinks\n")
    assert "## Results in short" in head and "docs/results.md" in head
    readme.rewrite(front, page)  # idempotent
    assert page.read_text() == text and front.read_text() == head
    page.write_text("no marker")
    with pytest.raises(ValueError, match="section: results"):
        readme.rewrite(front, page)


# ------------------------------------------------------------------------------------------------
# residual SAC's wrapper: a correction added to the reflex's action
# ------------------------------------------------------------------------------------------------


def _room(**kwargs):
    import gymnasium as gym
    import wallfollow  # noqa: F401

    return gym.make("WallFollowing-v1", **kwargs)


@pytest.mark.parametrize("reflex", ["paper", "safe"])
def test_residual_wrapper_zero_correction_is_the_reflex(reflex):
    """A zero correction drives the robot exactly as the reflex alone does: same observations, rewards,
    terminations and infos, step for step, over two episodes (failures and recoveries included)."""
    from sb3_cq import ResidualReflexWrapper

    plain = _room(reflex=reflex)
    wrapped = ResidualReflexWrapper(_room(reflex=reflex), plain.unwrapped.reflex)
    failures = 0
    for seed in (3, 4):
        o1, _ = plain.reset(seed=seed)
        o2, _ = wrapped.reset(seed=seed)
        done = False
        while not done:
            np.testing.assert_array_equal(wrapped.action(np.zeros(1)), plain.unwrapped.reflex(o1))
            o1, r1, te1, tr1, i1 = plain.step(plain.unwrapped.reflex(o1))
            o2, r2, te2, tr2, i2 = wrapped.step(np.zeros(1, np.float32))
            np.testing.assert_array_equal(o1, o2)
            assert (r1, te1, tr1) == (r2, te2, tr2)
            assert {k: i1[k] for k in ("failures", "collisions", "steer_total_deg")} == {
                k: i2[k] for k in ("failures", "collisions", "steer_total_deg")
            }
            np.testing.assert_array_equal(i1["pose"], i2["pose"])
            done = te1 or tr1
        failures += i1["failures"]
    if reflex == "paper":
        assert failures > 0  # the recovery after a failure was exercised too


def test_residual_wrapper_action_formula_and_bounds():
    import gymnasium as gym

    from sb3_cq import ResidualReflexWrapper
    from sb3_cq.residual import DEFAULT_SCALE

    class Inner(gym.Env):
        observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        action_space = gym.spaces.Box(np.array([-2.0, 0.0], np.float32), np.array([2.0, 1.0], np.float32))

        def reset(self, seed=None, options=None):
            return np.zeros(1, np.float32), {}

        def step(self, action):
            self.executed = action
            return np.zeros(1, np.float32), 0.0, False, False, {}

    env = ResidualReflexWrapper(Inner(), lambda obs: [1.5, 0.5])
    assert DEFAULT_SCALE == 0.5 and env.scale == 0.5
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    env.reset()
    # half ranges 2 and 0.5: a correction of (0.5, -1) moves the action by (0.5 * 2 * 0.5, -0.5 * 0.5)
    env.step(np.array([0.5, -1.0]))
    np.testing.assert_allclose(env.unwrapped.executed, [2.0, 0.25])
    env.step(np.array([1.0, 1.0]))  # 1.5 + 1 and 0.5 + 0.25, clipped to the bounds
    np.testing.assert_allclose(env.unwrapped.executed, [2.0, 0.75])
    assert env.unwrapped.executed.dtype == np.float32
    wide = ResidualReflexWrapper(Inner(), lambda obs: [-2.0, 0.0], scale=1.0)
    wide.reset()
    wide.step(np.array([1.0, 1.0]))
    np.testing.assert_allclose(wide.unwrapped.executed, [0.0, 0.5])
    with pytest.raises(ValueError, match="scale"):
        ResidualReflexWrapper(Inner(), lambda obs: [0.0, 0.0], scale=0)
    with pytest.raises(TypeError, match="Box"):
        ResidualReflexWrapper(_room(continuous=False), lambda obs: 0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0]))


# ------------------------------------------------------------------------------------------------
# the suites' spec lists
# ------------------------------------------------------------------------------------------------


def test_baselines_old_groups_keep_their_run_ids_and_new_groups_exist():
    from benchmarks.runner.zoo import zoo_hyperparams
    from benchmarks.suites.baselines import baseline_specs
    from benchmarks.suites.paper import ROOM
    from benchmarks.suites.run import SUITES

    specs = baseline_specs(SUITES["baselines"][1])
    ids = {s.run_id for s in specs}
    old = {
        f"{g}-{b}-s{s}"
        for b in ("10k", "100k")
        for g, n in (("caq", 15), ("reflex", 5), ("dqn", 5), ("ppo", 5), ("sac", 5))
        for s in range(n)
    }
    assert old <= ids
    by_group = {}
    for s in specs:
        by_group.setdefault((s.group, s.budget), []).append(s)
    assert set(by_group) == {
        (g, b)
        for g in ("caq", "reflex", "dqn", "ppo", "sac", "caq-tuned", "residual-sac")
        for b in ("10k", "100k")
    }
    tuned, _, tuned_source = zoo_hyperparams("caq", ROOM, conf="tuned")
    sac, sac_envs, _ = zoo_hyperparams("sac", ROOM)
    for budget, steps in (("10k", 10_000), ("100k", 100_000)):
        t, r = by_group[("caq-tuned", budget)], by_group[("residual-sac", budget)]
        assert [s.seed for s in t] == list(range(15)) and [s.seed for s in r] == list(range(5))
        for s in t:
            assert s.algo == "caq" and dict(s.hyperparams) == tuned and s.total_steps == steps
            assert s.hyperparams_source == tuned_source == "sb3_cq/zoo/hyperparams/caq_tuned.yml"
            assert s.phases[0].env_id == ROOM and s.eval_episodes == 10
        for s in r:
            assert s.algo == "residual_sac" and dict(s.hyperparams) == sac and s.n_envs == sac_envs
            assert s.total_steps == steps and s.phases[0].env_id == ROOM and s.eval_episodes == 10
        # the Table-1 CAQ group is unchanged
        caq = by_group[("caq", budget)]
        assert all(
            dict(s.hyperparams) == {"action_mode": "continuous", "reward_mode": "discounted"} for s in caq
        )


def test_paper_suite_has_a_safe_reflex_column():
    from benchmarks.suites.paper import paper_specs
    from benchmarks.suites.run import SUITES

    specs = paper_specs(SUITES["paper"][0])
    groups = {}
    for s in specs:
        groups.setdefault(s.group, []).append(s)
    paper_groups = [
        "reflex-room",
        "reflex-furnished",
        "caq-discrete-discounted",
        "caq-continuous-discounted",
        "caq-discrete-average",
        "caq-continuous-average",
        "retrain-furnished",
        "scratch-furnished",
    ]
    assert set(groups) == {*paper_groups, *(g + "-safe" for g in paper_groups)}
    for g in paper_groups:
        paper, safe = groups[g], groups[g + "-safe"]
        assert [s.run_id for s in paper] == [f"{g}-s{k}" for k in range(15)]
        assert [s.seed for s in safe] == list(range(15))
        for a, b in zip(paper, safe, strict=True):
            assert all(p.env_kwargs == () for p in a.phases)
            assert all(p.env_kwargs == (("reflex", "safe"),) for p in b.phases)
            # the same experiment otherwise
            assert [p.env_id for p in a.phases] == [p.env_id for p in b.phases]
            assert (a.algo, a.hyperparams, a.total_steps) == (b.algo, b.hyperparams, b.total_steps)


# ------------------------------------------------------------------------------------------------
# the moonshot line, on made-up summaries
# ------------------------------------------------------------------------------------------------


def _moonshot_data(tuned_reward=20.0, tuned_failures=10.0, missing=(), budgets=("10k", "100k")):
    import pandas as pd

    from benchmarks.report import Data

    rows, specs = [], []
    values = {  # group -> (evaluation reward, failures while learning) at the long budget
        "dqn": (2.0, 17_000.0),
        "ppo": (-10.0, 5_000.0),
        "sac": (18.0, 3_000.0),
        "residual-sac": (12.0, 400.0),
    }
    for budget in budgets:
        steps = int(budget[:-1]) * 1000
        for group, algo, n in (("caq-tuned", "caq", 3), *((g, g.replace("-", "_"), 2) for g in values)):
            reward, failures = (tuned_reward, tuned_failures) if group == "caq-tuned" else values[group]
            for seed in range(n):
                run_id = f"{group}-{budget}-s{seed}"
                if run_id in missing:
                    continue
                rows.append(
                    {
                        "run_id": run_id, "group": group, "algo": algo, "budget": budget, "seed": seed,
                        "eval/failures": 0.0, "eval/reward": reward + 0.1 * seed,
                        "room/cum_failures": failures + seed, "room/cum_collisions": 0.0,
                        "room/steps_to_learned": np.nan, "room/wall_to_learned": np.nan,
                        "room/steps_per_second": 100.0, "room/steps": float(steps),
                    }
                )  # fmt: skip
                specs.append({"group": group, "budget": budget, "phases": [{"steps": steps}]})
    empty = pd.DataFrame()
    return Data(None, pd.DataFrame(rows), empty, empty, empty, {"missing_runs": list(missing)}, specs)


def test_moonshot_holds_does_not_hold_and_not_measurable():
    from benchmarks.report import moonshot

    line = moonshot(_moonshot_data())
    assert "tuned CAQ at 10,000 steps reaches the evaluation reward of the best baseline" in line
    assert "100,000 steps" in line and "**holds**" in line
    # IQMs of the made-up runs: tuned CAQ 20.1 and 11 (3 runs), SAC 18.05 and 3,000.5 (2 runs)
    assert "tuned CAQ 20.10 [" in line and "vs sac 18.05 [" in line and "11.00 vs sac's 3,000" in line
    # the reward is not reached
    assert "**does not hold**" in moonshot(_moonshot_data(tuned_reward=17.0))
    # more than a tenth of the best baseline's failures (IQM 300.2 against sac's 3,000.5 is just over)
    assert "**does not hold**" in moonshot(_moonshot_data(tuned_failures=299.2))
    assert "**holds**" in moonshot(_moonshot_data(tuned_failures=299.0))
    # a partial suite: the long budget's SAC runs are not there yet
    partial = moonshot(_moonshot_data(missing=("sac-100k-s0", "sac-100k-s1")))
    assert "**not measurable**" in partial and "sac (100k)" in partial
    assert "**not measurable**" in moonshot(_moonshot_data(budgets=("10k",)))


@pytest.mark.slow
def test_report_safe_reflex_column(tmp_path):
    """The committed paper results copied as a made-up safe-reflex column (each group again with the
    "-safe" suffix): the paper reflex's claims table comes first and is unchanged, the safe reflex's
    follows with the paper reflex's verdicts beside its own, and its figures have their own files."""
    import json
    import shutil
    from pathlib import Path

    import pandas as pd

    from benchmarks.report import build_report

    committed = Path(__file__).resolve().parents[1] / "benchmarks" / "results" / "paper"
    out = tmp_path / "paper"
    shutil.copytree(committed, out, ignore=shutil.ignore_patterns("*.png"))
    runs = pd.read_csv(out / "runs.csv")
    safe_id = {
        r: f"{g}-safe-s{s}" for r, g, s in zip(runs["run_id"], runs["group"], runs["seed"], strict=True)
    }
    assert all(r == f"{g}-s{s}" for r, g, s in zip(runs["run_id"], runs["group"], runs["seed"], strict=True))
    safe = runs.assign(run_id=runs["run_id"].map(safe_id), group=runs["group"] + "-safe")
    pd.concat([runs, safe]).to_csv(out / "runs.csv", index=False)
    for name in ("evaluation.csv", "trajectories.csv"):
        t = pd.read_csv(out / name)
        pd.concat([t, t.assign(run_id=t["run_id"].map(safe_id))]).to_csv(out / name, index=False)
    for path in list((out / "episodes").glob("*.csv")):
        t = pd.read_csv(path)
        t.assign(run_id=t["run_id"].map(safe_id)).to_csv(
            out / "episodes" / f"{safe_id[path.stem]}.csv", index=False
        )
    specs = json.loads((out / "specs.json").read_text())
    specs += [{**sp, "group": sp["group"] + "-safe", "run_id": safe_id[sp["run_id"]]} for sp in specs]
    (out / "specs.json").write_text(json.dumps(specs))
    text = build_report(out).read_text()
    first = text.index("## Claims of section 4 and the conclusions\n")
    second = text.index("## Claims of section 4 and the conclusions, with the safe reflex")
    assert first < second
    old = (committed / "report.md").read_text()
    table = old[old.index("## Claims") : old.index("\n## ", old.index("## Claims") + 1)]
    assert text[first : first + len(table)] == table
    safe_table = text[second : text.index("\n## ", second + 1)]
    assert "| verdict | verdict, paper reflex |" in safe_table
    # the same data in both columns: every row's two verdicts agree
    rows = [r.split(" | ") for r in safe_table.splitlines() if r.startswith("| §")]
    assert rows and all(r[4].strip("*") == r[5] for r in rows)
    for name in ("figure3", "figure9", "figure6a"):
        assert (out / f"{name}-safe.png").stat().st_size > 10_000 and (out / f"{name}.png").exists()
    summary = (out / "summary.md").read_text()
    assert summary.index("claims of the paper hold.") < summary.index(
        "claims of the paper hold, with the safe"
    )
