"""Figures of the benchmark reports (matplotlib, Agg backend: no display needed).

- :func:`four_panel`: the paper's figures 3, 4, 5, 7 and 9: failures, reward, steer and units per
  episode, mean over runs with a 95% band, one line per method;
- :func:`metric_curves`: one metric, every algorithm, against environment steps (the baselines);
- :func:`return_curves`: episode return against cumulative environment steps, one panel per budget,
  for episodes of varying length (the gym-tasks suite);
- :func:`trajectory`: a trajectory drawn on the env's own top view (figures 6 and 8).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from benchmarks.stats import mean_band

PANELS = (
    ("failures", "failures per episode"),
    ("reward", "reward per episode"),
    ("steer", "steer per episode [deg]"),
    ("units_created", "units created per episode"),
)

COLORS = (
    "tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:gray",
    "tab:olive", "tab:cyan",
)  # fmt: skip


def _band(ax, x: np.ndarray, curves: np.ndarray, label: str, color: str, floor: float | None = None) -> None:
    mean, lo, hi = mean_band(curves)
    if floor is not None:  # counts cannot go below 0: do not draw a band there
        lo = np.maximum(lo, floor)
    ax.plot(x, mean, color=color, label=f"{label} (n={curves.shape[0]})", lw=1.5)
    ax.fill_between(x, lo, hi, color=color, alpha=0.2, lw=0)


def four_panel(
    curves: Mapping[str, Mapping[str, np.ndarray]],
    path: Path,
    title: str,
    reference: Mapping[str, float] | None = None,
    reference_label: str = "reflex only",
) -> Path:
    """``curves[method][metric]`` is a (runs, episodes) array; ``reference[metric]`` a dashed line."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, (metric, ylabel) in zip(axes.ravel(), PANELS, strict=True):
        for color, (method, by_metric) in zip(COLORS, curves.items(), strict=False):
            c = np.asarray(by_metric[metric], dtype=float)
            floor = 0.0 if metric in ("failures", "units_created", "steer") else None
            _band(ax, np.arange(1, c.shape[1] + 1), c, method, color, floor=floor)
        if reference and metric in reference and np.isfinite(reference[metric]):
            ax.axhline(reference[metric], color="gray", ls="--", lw=1, label=reference_label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("episode (250 steps)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"{title}\nmean over runs, shaded: 95% confidence band of the mean")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def metric_curves(
    curves: Mapping[str, np.ndarray],
    steps_per_point: float,
    path: Path,
    ylabel: str,
    title: str,
    smooth: int = 1,
    counts: bool = False,
    symlog: float | None = None,
) -> Path:
    """One metric, one line per algorithm: ``curves[algo]`` is (runs, episodes); points are averaged
    over ``smooth`` consecutive episodes per run before the band is computed. ``counts``: a
    non-negative count (failures, collisions), drawn on a symmetric-log axis with the band cut at 0;
    ``symlog``: a symmetric-log axis, linear within ±``symlog`` (the reward)."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for color, (algo, c) in zip(COLORS, curves.items(), strict=False):
        c = np.asarray(c, dtype=float)
        if smooth > 1 and c.shape[1] >= smooth:
            n = c.shape[1] // smooth
            c = c[:, : n * smooth].reshape(c.shape[0], n, smooth).mean(axis=2)
            x = (np.arange(n) + 1) * smooth * steps_per_point
        else:
            x = (np.arange(c.shape[1]) + 1) * steps_per_point
        _band(ax, x, c, algo, color, floor=0.0 if counts else None)
    if counts or symlog:  # values span orders of magnitude between algorithms: linear near 0 only
        ax.set_yscale("symlog", linthresh=symlog or 1.0)
    ax.set_xlabel("environment steps")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    note = f", {smooth}-episode averages" if smooth > 1 else ""
    ax.set_title(f"{title}\nmean over seeds, shaded: 95% band{note}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def on_step_grid(steps: np.ndarray, values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """One run's episode values on a step grid: the mean of the episodes that ended in each bin
    ``(edges[i], edges[i + 1]]``, NaN for a bin where none ended."""
    steps, values = np.asarray(steps, float), np.asarray(values, float)
    which = np.searchsorted(edges, steps, side="left") - 1
    out = np.full(len(edges) - 1, np.nan)
    for i in range(len(out)):
        inside = values[which == i]
        if inside.size:
            out[i] = inside.mean()
    return out


def return_curves(
    panels: Mapping[str, Mapping[str, Sequence[tuple[np.ndarray, np.ndarray]]]],
    path: Path,
    title: str,
    bins: int = 40,
) -> Path:
    """``panels[panel][group]`` lists each run's (cumulative steps at each episode's end, episode
    returns); each run is put on a grid of ``bins`` step bins over its group's steps
    (:func:`on_step_grid`), then the mean over runs with its 95% band is drawn per group (bins where no
    run has an episode left empty), on a log step axis."""
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.5), squeeze=False)
    for ax, (panel, groups) in zip(axes[0], panels.items(), strict=True):
        for color, (group, runs) in zip(COLORS, groups.items(), strict=False):
            # each group on its own grid: its budget may be a tenth or ten times another's
            last = max((float(s[-1]) for s, _ in runs if len(s)), default=1.0)
            edges = np.linspace(0.0, last, bins + 1)
            centres = (edges[:-1] + edges[1:]) / 2
            grid = np.array([on_step_grid(s, r, edges) for s, r in runs if len(s)])
            keep = np.isfinite(grid).any(axis=0) if grid.size else np.zeros(0, bool)
            if keep.any():  # bins where no run had an episode end are left out, not drawn as 0
                _band(ax, centres[keep], grid[:, keep], group, color)
        means = np.concatenate([line.get_ydata() for line in ax.get_lines()] or [np.zeros(1)])
        low, high = float(np.nanmin(means)), float(np.nanmax(means))
        pad = 0.15 * (high - low) + 1.0
        ax.set_ylim(low - pad, high + pad)  # the means decide the range (a 2-run band may be very wide)
        ax.set_xscale("log")  # budgets from thousands to a million steps in one panel
        ax.set_xlabel("environment steps (cumulative, all envs of a run; log scale)")
        ax.set_ylabel("episode return")
        ax.set_title(panel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(
        f"{title}\nmean over seeds of the episode returns in {bins} step bins per group\n"
        "shaded: 95% band (the axis range is the means')",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def trajectory(
    env_id: str, paths: Sequence[np.ndarray], path: Path, title: str, failures: np.ndarray | None = None
) -> Path:
    """Draw trajectories ((N, 2) arrays [m]) and failure points ((K, 2) [m], rings with a legend entry)
    on the env's top view (``env.unwrapped.draw``, which needs the ``render`` extra, with its legend and
    1 m scale bar); without it, draw the arena's polygons, the paths and the failures with matplotlib, on
    axes in metres."""
    import gymnasium as gym
    import wallfollow  # noqa: F401

    env = gym.make(env_id)
    env.reset(seed=0)
    paths = [np.asarray(p, dtype=float) for p in paths]
    failed = np.zeros((0, 2)) if failures is None else np.asarray(failures, dtype=float).reshape(-1, 2)
    try:
        image = env.unwrapped.draw(paths=paths, failures=failed)
    except ImportError:
        image = None
    fig, ax = plt.subplots(figsize=(8, 6.5))
    if image is not None:
        ax.imshow(image)
        ax.set_axis_off()
    else:
        for poly in env.unwrapped.arena.polygons:
            ax.fill(poly[:, 0], poly[:, 1], facecolor="none", edgecolor="black", lw=1.5)
        for color, p in zip(COLORS, paths, strict=False):
            ax.plot(p[:, 0], p[:, 1], color=color, lw=1.2, label="path")
            ax.plot(p[:1, 0], p[:1, 1], "o", color=color, ms=5, label="start of the episode")
        if len(failed):
            ax.plot(
                *failed.T, "o", mfc="none", mec="#c800c8", mew=1.5, ms=8, ls="", label="failure (backed off)"
            )
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(alpha=0.2)
        ax.legend(fontsize=8, loc="upper right")
        title += "\n(arena polygons)"
    env.close()
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
