"""Statistics for the benchmark reports.

- the paper's test of final performance (section 4: "a Student's t test"), and Welch's t-test beside it,
  since the variances of two learners rarely match;
- Holm's step-down correction for a family of tests;
- the interquartile mean (IQM) with bootstrap 95% confidence intervals and the probability of
  improvement, rliable's metrics (Agarwal et al., "Deep RL at the edge of the statistical precipice",
  NeurIPS 2021) with scipy's bootstrap;
- a 95% confidence band of a mean learning curve (Student t quantile over runs);
- the "learned" criterion shared by every suite: at most ``max_failures`` failures per episode over
  ``window`` consecutive episodes.

The tests, the correction and the intervals are the libraries' own (``scipy.stats.ttest_ind``,
``statsmodels.stats.multitest.multipletests``, ``scipy.stats.t.interval``, ``scipy.stats.linregress``,
rliable's ``aggregate_iqm`` and ``probability_of_improvement``); what is written here says why beside it:
the checks of the input (the libraries return NaN where a report must fail), the t-tests of two constant
samples (NaN from scipy, a certain answer here), and the bootstrap intervals (:func:`iqm_ci`, :func:`poi_ci`).

Pure numpy/scipy/statsmodels/rliable: no SB3, no environment.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps
from statsmodels.stats.multitest import multipletests


@dataclass(frozen=True)
class TTest:
    """A two-sample t-test: the statistic, the degrees of freedom, the two-sided p-value."""

    statistic: float
    df: float
    p_value: float


def _clean(sample: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    x = np.asarray(sample, dtype=float).ravel()
    if x.size < 2:
        raise ValueError(f"{name} needs at least 2 values for a t-test, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} holds non-finite values (NaN or inf): {x.tolist()}")
    return x


def student_t(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray) -> TTest:
    """Student's two-sample t-test with pooled variance (the paper's test), two-sided
    (``scipy.stats.ttest_ind(a, b, equal_var=True)``)."""
    return _t_test(_clean(a, "sample a"), _clean(b, "sample b"), equal_var=True)


def welch_t(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray) -> TTest:
    """Welch's unequal-variance two-sample t-test with the Welch–Satterthwaite df, two-sided
    (``scipy.stats.ttest_ind(a, b, equal_var=False)``)."""
    return _t_test(_clean(a, "sample a"), _clean(b, "sample b"), equal_var=False)


def _t_test(x: np.ndarray, y: np.ndarray, equal_var: bool) -> TTest:
    if x.var() == 0.0 and y.var() == 0.0:
        # Both samples constant: scipy's statistic and p-value are NaN (0 / 0). Equal means give no
        # evidence, different means are certain; the df is then the pooled one in both tests.
        diff, df = x.mean() - y.mean(), float(x.size + y.size - 2)
        if diff == 0.0:
            return TTest(0.0, df, 1.0)
        return TTest(float(np.sign(diff) * np.inf), df, 0.0)
    res = sps.ttest_ind(x, y, equal_var=equal_var)
    return TTest(float(res.statistic), float(res.df), float(res.pvalue))


def holm(p_values: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (family-wise error control), in the input order
    (``statsmodels.stats.multitest.multipletests(p, method="holm")``).

    Sorted ascending, p_(k) is multiplied by (m - k + 1); the running maximum keeps the adjusted
    values monotone, and they are capped at 1. statsmodels does not check its input: a p-value outside
    [0, 1] (a bug upstream) is refused here.
    """
    p = np.asarray(p_values, dtype=float)
    if p.ndim != 1:
        raise ValueError(f"holm() takes a flat sequence of p-values, got shape {p.shape}")
    if np.any((p < 0) | (p > 1)) or not np.all(np.isfinite(p)):
        raise ValueError(f"p-values must lie in [0, 1], got {p.tolist()}")
    if p.size == 0:
        return p
    return np.asarray(multipletests(p, method="holm")[1], dtype=float)


def iqm(scores: Sequence[float] | np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of the scores (a 25% trimmed mean)."""
    from rliable import metrics

    x = np.asarray(scores, dtype=float).reshape(-1, 1)
    if x.size == 0:
        raise ValueError("iqm() needs at least one score")
    return float(metrics.aggregate_iqm(x))


def iqm_ci(
    scores: Sequence[float] | np.ndarray, reps: int = 5_000, seed: int = 0, size: float = 0.95
) -> tuple[float, float, float]:
    """IQM and its bootstrap confidence interval over runs (percentile method).

    ``scores`` are one number per run of one task, so rliable's stratified bootstrap (runs resampled
    within each task) is the plain bootstrap over runs; it is computed with ``scipy.stats.bootstrap``
    because ``rliable.library`` cannot be imported with pandas 3 (its dependency ``arch`` 7.x breaks,
    and rliable 1.2 refuses arch 8). The statistic is rliable's own ``aggregate_iqm``.
    Returns (iqm, low, high).
    """
    x = np.asarray(scores, dtype=float).ravel()
    if x.size < 2:
        raise ValueError(f"iqm_ci() needs at least 2 runs, got {x.size}")
    point = iqm(x)
    if np.all(x == x[0]):
        return point, point, point
    res = sps.bootstrap(
        (x,),
        _iqm_stat,
        n_resamples=reps,
        confidence_level=size,
        method="percentile",
        vectorized=True,
        rng=np.random.default_rng(seed),
    )
    return point, float(res.confidence_interval.low), float(res.confidence_interval.high)


def _iqm_stat(sample: np.ndarray, axis: int = -1) -> np.ndarray:
    return sps.trim_mean(sample, proportiontocut=0.25, axis=axis)


def probability_of_improvement(
    x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray, higher_is_better: bool = True
) -> float:
    """P(X > Y) for a run of X and a run of Y drawn at random, ties counting 1/2 (rliable's
    ``metrics.probability_of_improvement``: the Mann–Whitney U statistic over n_x n_y). For
    lower-is-better metrics (failures) the scores are negated first, so the result is always "the
    probability that X is better than Y"."""
    from rliable import metrics

    sx = np.asarray(x, dtype=float).reshape(-1, 1)
    sy = np.asarray(y, dtype=float).reshape(-1, 1)
    if sx.size == 0 or sy.size == 0:
        raise ValueError("probability_of_improvement() needs at least one run on each side")
    if not higher_is_better:
        sx, sy = -sx, -sy
    return float(metrics.probability_of_improvement(sx, sy))


def _poi_stat(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """Vectorised P(a > b) + P(a = b) / 2 over the last axis (for the bootstrap)."""
    diff = a[..., :, None] - b[..., None, :]
    return np.mean((diff > 0) + 0.5 * (diff == 0), axis=(-2, -1))


def poi_ci(
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    higher_is_better: bool = True,
    reps: int = 2_000,
    seed: int = 0,
) -> tuple[float, float, float]:
    """Probability of improvement of X over Y with its 95% CI from an independent bootstrap of the
    two sets of runs (rliable's ``StratifiedIndependentBootstrap`` for one task), percentile method."""
    sign = 1.0 if higher_is_better else -1.0
    sx = sign * np.asarray(x, dtype=float).ravel()
    sy = sign * np.asarray(y, dtype=float).ravel()
    point = probability_of_improvement(sx, sy)
    if sx.size < 2 or sy.size < 2:
        return point, float("nan"), float("nan")
    res = sps.bootstrap(
        (sx, sy),
        _poi_stat,
        n_resamples=reps,
        method="percentile",
        paired=False,
        vectorized=True,
        rng=np.random.default_rng(seed),
    )
    lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
    if not np.isfinite(lo):  # degenerate bootstrap distribution (e.g. complete separation)
        lo = hi = point
    return point, lo, hi


def mean_band(curves: np.ndarray, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs (axis 0) of learning curves (runs x points), with the t-based confidence band.

    NaN entries (a run that ended earlier) are left out point by point. Returns (mean, low, high).
    """
    c = np.asarray(curves, dtype=float)
    if c.ndim != 2:
        raise ValueError(f"mean_band() takes a (runs, points) array, got shape {c.shape}")
    n = np.sum(np.isfinite(c), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # columns with 0 or 1 runs: handled below
        mean = np.nanmean(np.where(n > 0, c, 0.0), axis=0)
        sd = np.nanstd(c, axis=0, ddof=1) if c.shape[0] > 1 else np.zeros(c.shape[1])
        scale = sd / np.sqrt(np.maximum(n, 1))
        # one run (or none) at a point, or runs all equal there: no band (scipy wants a positive scale)
        band = (n > 1) & (scale > 0)
        df = np.maximum(n - 1, 1)
        low, high = sps.t.interval(confidence, df, loc=mean, scale=np.where(band, scale, 1.0))
    return mean, np.where(band, low, mean), np.where(band, high, mean)


def steps_to_learned(
    failures: Sequence[float] | np.ndarray,
    steps_at_end: Sequence[float] | np.ndarray,
    max_failures: float = 1.0,
    window: int = 5,
) -> float:
    """Environment steps until the robot has "learned": the end of the first window of ``window``
    consecutive episodes with at most ``max_failures`` failures each. NaN if never reached.

    ``failures[k]`` is episode k's failure count and ``steps_at_end[k]`` the cumulative environment
    step count when it ended.
    """
    f = np.asarray(failures, dtype=float)
    s = np.asarray(steps_at_end, dtype=float)
    if f.shape != s.shape:
        raise ValueError(f"failures and steps_at_end differ in shape: {f.shape} vs {s.shape}")
    if window < 1:
        raise ValueError(f"window must be at least 1 episode, got {window}")
    run = 0
    for k, value in enumerate(f):
        run = run + 1 if value <= max_failures else 0
        if run >= window:
            return float(s[k])
    return float("nan")


def slope_test(curves: np.ndarray) -> tuple[float, float]:
    """Is a learning curve flat? Fit one least-squares line per run (value vs episode index) and
    test whether the mean slope differs from zero (one-sample t-test over runs).

    Returns (mean slope per episode, two-sided p-value).
    """
    c = np.asarray(curves, dtype=float)
    if c.ndim != 2 or c.shape[0] < 2 or c.shape[1] < 2:
        raise ValueError(f"slope_test() needs at least 2 runs of at least 2 points, got shape {c.shape}")
    x = np.arange(c.shape[1], dtype=float)
    slopes = np.array([sps.linregress(x, row).slope for row in c])
    if np.allclose(slopes, slopes[0]):
        # every run has the same slope: scipy's one-sample test is NaN (0 / 0); the slope is certain
        return float(slopes.mean()), (1.0 if slopes[0] == 0 else 0.0)
    res = sps.ttest_1samp(slopes, 0.0)
    return float(slopes.mean()), float(res.pvalue)
