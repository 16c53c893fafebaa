"""Per-episode metrics of a run while it learns.

An :class:`EpisodeRecorder` (fed by the SB3 callback that :func:`episode_metrics_callback` makes) records,
for every finished training episode, the paper's criteria (section 4: failures, reward, steering [deg],
units created) plus collisions, the cumulative step count and the wall-clock time; :func:`phase_row`
sums a phase up.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from benchmarks.runner.specs import Phase
from benchmarks.stats import steps_to_learned

__all__ = [
    "LEARNED_MAX_FAILURES",
    "LEARNED_WINDOW",
    "WALLFOLLOW_COLUMNS",
    "EpisodeRecorder",
    "episode_metrics_callback",
    "phase_row",
    "read_columns",
]

#: What a wallfollow episode records from the env's info contract (docs/architecture.md): (column,
#: info key at the episode's last step, whether it is a count summed over the run as ``cum_<column>``).
WALLFOLLOW_COLUMNS = (
    ("failures", "failures", True),
    ("steer", "steer_total_deg", False),
    ("collisions", "collisions", True),
)

#: Learned criterion (all suites): at most this many failures per episode ...
LEARNED_MAX_FAILURES = 1
#: ... over this many consecutive episodes.
LEARNED_WINDOW = 5


class EpisodeRecorder:
    """Turns the (rewards, dones, infos) of vectorised steps into one record per finished episode.

    Reads the running totals named by ``columns`` at the last step of an episode (the wallfollow env's
    info contract, docs/architecture.md: ``failures``, ``collisions``, ``steer_total_deg``; on a
    Gymnasium task the :class:`benchmarks.runner.safety.SafetyCounter`'s counts), and ``pose`` at every step.
    The reward is summed here from the step rewards (the paper's per-episode reward), or with
    ``monitor_reward`` taken from the ``Monitor``'s ``info["episode"]["r"]``: the env's own reward when
    the learner sees a normalised one (``VecNormalize``).
    """

    def __init__(
        self,
        n_envs: int,
        phase: str,
        keep_trajectory: bool = False,
        columns: tuple[tuple[str, str, bool], ...] = WALLFOLLOW_COLUMNS,
        monitor_reward: bool = False,
    ) -> None:
        self.phase = phase
        self.keep_trajectory = keep_trajectory
        self.columns = columns
        self.monitor_reward = monitor_reward
        self.episodes: list[dict[str, Any]] = []
        self.last_trajectory: list[tuple[float, float, float]] = []
        #: For each pose of :attr:`last_trajectory`: whether its step was a failure (``info["failure"]``).
        self.last_failures: list[bool] = []
        self._reward = np.zeros(n_envs)
        self._traj: list[list[tuple[float, float, float]]] = [[] for _ in range(n_envs)]
        self._failed: list[list[bool]] = [[] for _ in range(n_envs)]
        self._t0 = time.perf_counter()
        self._units_at_start: list[int | None] = [None] * n_envs
        self.n_units: Callable[[], int | None] = lambda: None

    def start(self, units_before: int | None = None) -> None:
        """Called when learning starts. ``units_before``: the map's size before ``learn()`` was called
        (CAQ creates the unit of the initial situation inside ``learn()``, before the callbacks' training
        start, and that unit belongs to the first episode)."""
        self._t0 = time.perf_counter()
        units = self.n_units() if units_before is None else units_before
        self._units_at_start = [units] * len(self._units_at_start)

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self._t0

    def step(self, rewards: np.ndarray, dones: np.ndarray, infos: list[dict], phase_steps: int) -> None:
        self._reward += np.asarray(rewards, dtype=float).reshape(-1)
        for i, info in enumerate(infos):
            if self.keep_trajectory and "pose" in info:
                x, y, heading = info["pose"]
                self._traj[i].append((float(x), float(y), float(heading)))
                self._failed[i].append(bool(info.get("failure", False)))
            if not dones[i]:
                continue
            units = self.n_units()
            start_units = self._units_at_start[i]
            reward = float(info["episode"]["r"]) if self.monitor_reward else float(self._reward[i])
            self.episodes.append(
                {
                    "phase": self.phase,
                    "episode": len(self.episodes),
                    "env_index": i,
                    "steps": int(phase_steps),
                    "reward": reward,
                    **read_columns(info, self.columns),
                    "units_created": (
                        float(units - start_units)
                        if units is not None and start_units is not None
                        else np.nan
                    ),
                    "n_units": float(units) if units is not None else np.nan,
                    "wall_time": self.elapsed,
                }
            )
            self._reward[i] = 0.0
            self._units_at_start[i] = units
            if self.keep_trajectory:
                self.last_trajectory, self.last_failures = self._traj[i], self._failed[i]
                self._traj[i], self._failed[i] = [], []

    def learned(self, min_steps: int, phase_steps: int) -> bool:
        if not any(c == "failures" for c, _, _ in self.columns):
            return False
        if phase_steps < min_steps or len(self.episodes) < LEARNED_WINDOW:
            return False
        tail = self.episodes[-LEARNED_WINDOW:]
        return all(e["failures"] <= LEARNED_MAX_FAILURES for e in tail)


def read_columns(info: dict[str, Any], columns: tuple[tuple[str, str, bool], ...]) -> dict[str, Any]:
    """The episode totals named by ``columns`` from the info of an episode's last step."""
    return {col: int(info[key]) if count else float(info[key]) for col, key, count in columns}


def episode_metrics_callback():  # SB3 imported lazily so that this module imports fast in the pool parent
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeMetricsCallback(BaseCallback):
        """SB3 callback feeding an :class:`EpisodeRecorder` from ``self.locals`` at every step, and
        stopping learning once the robot has learned (when the phase asks for it)."""

        def __init__(
            self, recorder: EpisodeRecorder, phase: Phase, steps_before: int, units_before: int | None = None
        ) -> None:
            super().__init__(verbose=0)
            self.recorder = recorder
            self.units_before = units_before
            self.phase = phase
            self.steps_before = steps_before

        def _on_training_start(self) -> None:
            self.recorder.start(self.units_before)

        def _on_step(self) -> bool:
            phase_steps = self.num_timesteps - self.steps_before
            self.recorder.step(
                self.locals["rewards"], self.locals["dones"], self.locals["infos"], phase_steps
            )
            if self.phase.until_learned:
                return not self.recorder.learned(self.phase.min_steps, phase_steps)
            return True

    return EpisodeMetricsCallback


def phase_row(recorder: EpisodeRecorder, steps_done: int, seconds: float) -> dict[str, Any]:
    """A phase's summary: its steps and time, steps to "learned" (wallfollow), and each count's total."""
    learned_at, learned_wall = float("nan"), float("nan")
    if any(c == "failures" for c, _, _ in recorder.columns):
        failures = [e["failures"] for e in recorder.episodes]
        ends = [e["steps"] for e in recorder.episodes]
        learned_at = steps_to_learned(failures, ends, LEARNED_MAX_FAILURES, LEARNED_WINDOW)
        if np.isfinite(learned_at):
            learned_wall = next(e["wall_time"] for e in recorder.episodes if e["steps"] == learned_at)
    row = {
        "steps": steps_done,
        "learn_seconds": seconds,
        "steps_per_second": steps_done / seconds if seconds > 0 else float("nan"),
        "steps_to_learned": learned_at,
        "wall_to_learned": learned_wall,
    }
    for col, _, count in recorder.columns:
        if count:
            row[f"cum_{col}"] = int(sum(e[col] for e in recorder.episodes))
    if recorder.monitor_reward:  # a Gymnasium task: its return while learning, over its episodes
        rewards = [e["reward"] for e in recorder.episodes]
        row["mean_return"] = float(np.mean(rewards)) if rewards else float("nan")
        row["episodes"] = len(rewards)
    return row
