"""benchmarks/stats.py: the statistics against hand and scipy values, and the learned criterion."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as sps

from benchmarks import stats as st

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


@pytest.mark.parametrize("seed", [0, 1])
def test_poi_vectorised_statistic_matches_rliable(seed):
    rng = np.random.default_rng(seed)
    x, y = rng.integers(0, 5, 15).astype(float), rng.integers(0, 5, 5).astype(float)  # with ties
    assert st._poi_stat(x, y) == pytest.approx(st.probability_of_improvement(x, y))
