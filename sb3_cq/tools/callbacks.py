"""TensorBoard callbacks for the paper's per-episode metrics and pictures, for any SB3 algorithm.

Millán, Posenato & Dedieu (2002), section 4, measure every 250-step episode by its *failures* (steps
out of the lane), accumulated *reward*, *steering* (total degrees steered) and the *units* the map
created; figure 1 shows, for units of the map, the area of the arena where each one is active.

- :class:`EpisodeMetricsCallback` records those per-episode figures as scalars (one point per episode,
  at the step the episode ended), plus collisions, length and the map's size, and the model's
  hyperparameters as a text table and as TensorBoard hparams at the start of training. The rows are
  also kept in :attr:`EpisodeMetricsCallback.episodes` for Python use.
- :class:`TrajectoryImageCallback` logs, after the first episode and then every ``picture_freq``
  episodes, two images: the robot's trajectory over that episode drawn in the arena with the lane band
  and its failure points, and (for a model with a map, ``model.policy.itpm``) the same trajectory's
  points coloured by the unit that was active there (the nearest unit, section 2), like figure 1. Each
  is titled with the env id, the algorithm, the episode and the timestep, and carries the env's legend
  and 1 m scale bar.

Both work from Python (``model.learn(..., callback=[EpisodeMetricsCallback(), TrajectoryImageCallback()])``)
and from an RL Zoo YAML (``callback: [sb3_cq.tools.callbacks.EpisodeMetricsCallback, ...]``), for CAQ and for
the SB3 baselines, so all runs compare in one TensorBoard view. They read what the env puts in ``info``
(``failures``, ``collisions``, ``steer_total_deg``, ``failure``, ``pose``: docs/architecture.md) and
draw through the env's ``draw(paths=, points=, failures=, title=)``; they do not import
:mod:`wallfollow`. Metrics an env does not report are simply not logged.

Everything goes through SB3's logger (``self.logger.record``), so each of its output formats gets what
fits it: the per-episode scalars go to TensorBoard, CSV and JSON (not to stdout, where the algorithm's
own table shows the rollout means); the hyperparameters' text table, the :class:`~stable_baselines3.
common.logger.HParam` record and the :class:`~stable_baselines3.common.logger.Image` pictures go to
TensorBoard only (SB3's CSV, JSON and stdout formats take no images); an output format SB3 does not
ship (a custom :class:`~stable_baselines3.common.logger.KVWriter`) gets every record. A callback's
records are written at once, at the step of the episode end, without flushing what the algorithm has
recorded for its own next dump. With no output that takes them (no ``tensorboard_log=`` / zoo ``-tb``,
no CSV or JSON format) they warn once and only keep their Python records (and the picture files when
``save_dir`` is given).
"""

from __future__ import annotations

import colorsys
import inspect
import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import (
    CSVOutputFormat,
    HParam,
    HumanOutputFormat,
    Image,
    JSONOutputFormat,
    KVWriter,
    Logger,
    TensorBoardOutputFormat,
)

__all__ = ["EpisodeMetricsCallback", "TrajectoryImageCallback", "unit_colors"]

# Per-episode metric name -> the env's running total in info (docs/architecture.md).
_ENV_TOTALS = (("failures", "failures"), ("collisions", "collisions"), ("steer_deg", "steer_total_deg"))

# Constructor arguments that are plumbing, not hyperparameters.
_NOT_HYPERPARAMETERS = frozenset(
    {"self", "policy", "env", "tensorboard_log", "verbose", "seed", "device", "_init_setup_model", "reflex"}
)


#: SB3 output formats that take no text table, hparams or images (they raise FormatUnsupportedError).
TENSORBOARD_ONLY = ("stdout", "log", "json", "csv")
#: The per-episode scalars: TensorBoard, CSV and JSON; not stdout (one table per episode end).
NOT_STDOUT = ("stdout", "log")


# The names ``exclude=`` uses for SB3's output formats (stable_baselines3.common.logger).
_FORMAT_NAMES: tuple[tuple[type[KVWriter], tuple[str, ...]], ...] = (
    (HumanOutputFormat, ("stdout", "log")),
    (CSVOutputFormat, ("csv",)),
    (JSONOutputFormat, ("json",)),
    (TensorBoardOutputFormat, ("tensorboard",)),
)


def _has_output(logger: Logger, exclude: tuple[str, ...]) -> bool:
    """Whether some output format of the logger takes a record with this ``exclude``."""
    return any(_takes(output, exclude) for output in logger.output_formats)


def _takes(output: KVWriter, exclude: tuple[str, ...]) -> bool:
    """Whether the output format writes a record with this ``exclude`` (an unknown format: yes)."""
    names = next((names for cls, names in _FORMAT_NAMES if isinstance(output, cls)), ())
    return not any(name in exclude for name in names)


def _write_now(logger: Logger, records: Mapping[str, tuple[Any, tuple[str, ...]]], step: int) -> None:
    """``logger.record`` each ``key: (value, exclude)`` and dump them at ``step``, alone.

    What the algorithm has recorded since its last dump (its ``train/...`` values, say) is set aside
    and put back, so that it is written at the algorithm's own dump, with its own step, as without
    the callback; an output format that takes none of the records is left out of this dump (SB3's
    stdout format would warn about an empty table).

    :param logger: the model's SB3 logger
    :param records: key -> (value, the output formats that must not get it)
    :param step: the x value of the records (``num_timesteps``)
    """
    pending = (dict(logger.name_to_value), dict(logger.name_to_count), dict(logger.name_to_excluded))
    formats = logger.output_formats
    logger.name_to_value.clear()
    logger.name_to_count.clear()
    logger.name_to_excluded.clear()
    logger.output_formats = [
        output for output in formats if any(_takes(output, exclude) for _, exclude in records.values())
    ]
    try:
        for key, (value, exclude) in records.items():
            logger.record(key, value, exclude=exclude)
        logger.dump(step)
    finally:
        logger.output_formats = formats
        logger.name_to_value.update(pending[0])
        logger.name_to_count.update(pending[1])
        logger.name_to_excluded.update(pending[2])


def _itpm(model: Any) -> Any | None:
    """The model's map (``model.policy.itpm``, docs/architecture.md), or None for other algorithms."""
    return getattr(getattr(model, "policy", None), "itpm", None)


def _hparam_value(value: Any) -> bool | int | float | str:
    """A value TensorBoard's hparams plugin accepts (bool, int, float, str)."""
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.generic):
        return value.item()
    if callable(value) and not isinstance(value, type):
        # A schedule (the zoo turns learning_rate: 0.1 into ConstantSchedule): its value at the start.
        try:
            return float(value(1.0))
        except (TypeError, ValueError):
            pass
    return repr(value)


def hyperparameters(model: Any) -> dict[str, bool | int | float | str]:
    """The model's constructor hyperparameters, read back from the model.

    :param model: an SB3 algorithm
    :return: ``{"algo": class name, name: value, ...}`` for every constructor argument stored on the model
    """
    params: dict[str, bool | int | float | str] = {"algo": type(model).__name__}
    for name in inspect.signature(type(model).__init__).parameters:
        if name in _NOT_HYPERPARAMETERS or not hasattr(model, name):
            continue
        params[name] = _hparam_value(getattr(model, name))
    return params


class EpisodeMetricsCallback(BaseCallback):
    """The paper's per-episode metrics (Millán, Posenato & Dedieu 2002, section 4) as TensorBoard scalars.

    At the end of each episode of each env it writes, at ``x = num_timesteps``:
    ``episode/reward``, ``episode/length``, ``episode/failures`` (steps out of the lane),
    ``episode/steer_deg`` (total degrees steered), ``episode/collisions``; for a model with a map also
    ``episode/units_created`` (units added since the previous episode end; with several envs sharing
    one map, by all of them) and the map's size ``episode/map_units``, ``episode/map_edges``. The
    reward and length come from Monitor's ``info["episode"]`` when present, else are summed here; the
    other metrics are the env's running totals in the episode's last ``info`` (``failures``,
    ``collisions``, ``steer_total_deg``). At the start of training the hyperparameters are written as a
    text table (``hyperparameters``) and as TensorBoard hparams.

    Through SB3's logger: the scalars go to its TensorBoard, CSV and JSON outputs; the text table
    and the hparams to TensorBoard only.

    :param log_hparams: write the hyperparameters at the start of training
    :param verbose: 0 silent, 1 warns when there is no TensorBoard, CSV or JSON output
    """

    def __init__(self, log_hparams: bool = True, verbose: int = 1) -> None:
        super().__init__(verbose)
        self.log_hparams = log_hparams
        #: One dict per finished episode, in order: episode, env, timesteps, reward, length and the
        #: metrics above that the env and model provide.
        self.episodes: list[dict[str, float | int]] = []
        self._logs = False
        self._returns = np.zeros(0)
        self._lengths = np.zeros(0, dtype=np.int64)
        self._units_seen = 0

    def _on_training_start(self) -> None:
        self._logs = _has_output(self.logger, NOT_STDOUT)
        if not self._logs and self.verbose > 0:
            warnings.warn(
                "EpisodeMetricsCallback: the model has no TensorBoard output (pass tensorboard_log= or the "
                "zoo's -tb) and no CSV or JSON one; the per-episode metrics are only kept in .episodes",
                stacklevel=2,
            )
        n_envs = self.training_env.num_envs
        self._returns = np.zeros(n_envs)
        self._lengths = np.zeros(n_envs, dtype=np.int64)
        itpm = _itpm(self.model)
        # On a fresh start the unit made for the first observation (at the first reset) is episode 1's.
        fresh = self.model.num_timesteps == 0
        self._units_seen = 0 if itpm is None or fresh else int(itpm.n_units)
        if self.log_hparams and _has_output(self.logger, TENSORBOARD_ONLY):
            self._write_hyperparameters()

    def _write_hyperparameters(self) -> None:
        params = hyperparameters(self.model)
        table = "| hyperparameter | value |\n| --- | --- |\n" + "\n".join(
            f"| {name} | {getattr(self.model, name, value)!r} |"
            if callable(getattr(self.model, name, None))
            else f"| {name} | {value} |"
            for name, value in params.items()
        )
        # The metric names tell the hparams plugin which scalar series to show beside the parameters
        # (their values are read from those series, not from here).
        metrics = dict.fromkeys(("episode/reward", "episode/failures", "episode/steer_deg"), 0.0)
        records = {
            "hyperparameters": (table, TENSORBOARD_ONLY),
            "hparams": (HParam(params, metrics), TENSORBOARD_ONLY),
        }
        _write_now(self.logger, records, self.num_timesteps)

    def _on_step(self) -> bool:
        self._returns += np.asarray(self.locals["rewards"], dtype=np.float64)
        self._lengths += 1
        dones = np.asarray(self.locals["dones"])
        infos = self.locals["infos"]
        for env_index in np.flatnonzero(dones):
            self._end_episode(int(env_index), infos[env_index])
        return True

    def _end_episode(self, env_index: int, info: dict[str, Any]) -> None:
        monitor = info.get("episode", {})
        row: dict[str, float | int] = {
            "episode": len(self.episodes) + 1,
            "env": env_index,
            "timesteps": self.num_timesteps,
            "reward": float(monitor.get("r", self._returns[env_index])),
            "length": int(monitor.get("l", self._lengths[env_index])),
        }
        for name, key in _ENV_TOTALS:
            if key in info:
                row[name] = info[key]
        itpm = _itpm(self.model)
        if itpm is not None:
            n_units = int(itpm.n_units)
            row["units_created"] = n_units - self._units_seen
            row["map_units"] = n_units
            row["map_edges"] = int(itpm.n_edges)
            self._units_seen = n_units
        self._returns[env_index] = 0.0
        self._lengths[env_index] = 0
        self.episodes.append(row)
        if self._logs:
            records = {
                f"episode/{name}": (value, NOT_STDOUT)
                for name, value in row.items()
                if name not in ("episode", "env", "timesteps")
            }
            _write_now(self.logger, records, self.num_timesteps)


def unit_colors(n: int) -> list[tuple[int, int, int]]:
    """``n`` distinct, saturated colours (golden-ratio hue steps), one per map unit.

    :param n: number of colours
    :return: a list of ``(r, g, b)`` in 0..255
    """
    golden = 0.618033988749895
    return [
        tuple(round(255 * c) for c in colorsys.hsv_to_rgb((i * golden) % 1.0, 0.85, 0.9))  # type: ignore[misc]
        for i in range(n)
    ]


#: Qualitative colours (matplotlib's tab10 without its grey) for the highlighted units; the rest are grey.
HIGHLIGHT_COLORS = (
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (188, 189, 34),
    (23, 190, 207),
)
OTHER_UNITS_COLOR = (190, 190, 190)


def _check_highlight(highlight: Any) -> None:
    valid = highlight is None or (
        isinstance(highlight, (int, np.integer))
        and not isinstance(highlight, bool)
        and 1 <= highlight <= len(HIGHLIGHT_COLORS)
    )
    if not valid:
        raise ValueError(f"highlight must be None or 1..{len(HIGHLIGHT_COLORS)} units, got {highlight!r}")


def units_points(
    positions_xy: np.ndarray,
    observations: np.ndarray,
    unit_positions: np.ndarray,
    highlight: int | None = None,
) -> list[tuple[np.ndarray, tuple[int, int, int]]]:
    """The points of a trajectory grouped by the map unit active at each (figure 1 of the paper).

    The active unit for an observation is the nearest one, in Euclidean distance (section 2, note 1).

    :param positions_xy: (T, 2) robot positions [m]
    :param observations: (T, D) the observations sensed at those positions
    :param unit_positions: (n, D) the units' positions w_i in observation space
    :param highlight: None: every unit in its own colour from :func:`unit_colors` (indexed by unit
        number, so a unit keeps its colour from one picture to the next); k: only the k units active at
        the most points get a colour (:data:`HIGHLIGHT_COLORS`, by rank; at most 9), the others are grey,
        which shows the regions of the arena a unit is in charge of, as figure 1 does for two units
    :return: ``[(points (k, 2) [m], (r, g, b)), ...]``, one entry per unit active somewhere on the path
        (grey ones first, so the highlighted ones are drawn on top)
    """
    _check_highlight(highlight)
    if len(unit_positions) == 0 or len(observations) == 0:
        return []
    squared = ((observations[:, None, :] - unit_positions[None, :, :]) ** 2).sum(axis=-1)
    winners = squared.argmin(axis=1)
    units, counts = np.unique(winners, return_counts=True)
    if highlight is None:
        colors = unit_colors(int(units.max()) + 1)
        return [(positions_xy[winners == unit], colors[unit]) for unit in units]
    # Most active first; ties by unit number (a stable sort of the units, which are ascending).
    ranked = units[np.argsort(-counts, kind="stable")][:highlight]
    grey = [(positions_xy[winners == unit], OTHER_UNITS_COLOR) for unit in units if unit not in ranked]
    return grey + [
        (positions_xy[winners == unit], HIGHLIGHT_COLORS[rank]) for rank, unit in enumerate(ranked)
    ]


class TrajectoryImageCallback(BaseCallback):
    """Pictures of the robot's last episode in TensorBoard (Millán, Posenato & Dedieu 2002, figures 1 and 6).

    After the first episode and every ``picture_freq``-th one (episodes 1, N, 2N, ... of env
    ``env_index``) it logs ``pictures/trajectory``: the episode's path drawn in the arena with the lane
    band and the episode's failure points (``info["pose"]`` on the steps with ``info["failure"]``: where
    the robot backed off to), as rings (the env's ``draw``), and, for a model with a map,
    ``pictures/map_units``: the same path's points coloured by the unit active at each, like figure 1
    (units live in sensor space; this shows where in the arena each one is in charge). The map is the
    one at the end of the episode. Each picture is titled (:attr:`last_titles`) with the env id, the
    algorithm, the episode and the timestep it ended at (the record's step), and the trajectory's with
    the episode's failures; the env's legend and 1 m scale bar are in it. The pictures are drawn after
    the VecEnv's automatic reset, so the robot itself appears at the next episode's start.

    :param picture_freq: log pictures every this many episodes (and after the first one)
    :param env_index: which env of the VecEnv to follow
    :param save_dir: if given, also write ``trajectory_<episode>.png`` (and ``map_units_<episode>.png``)
        there; needs imageio (the ``render`` extra)
    :param highlight_units: in ``map_units``, colour only the this-many units active at the most points
        of the episode and draw the others grey (figure 1 shows two); None colours every unit
    :param verbose: 0 silent, 1 warns when there is nothing to write to or the env reports no ``pose``
    """

    def __init__(
        self,
        picture_freq: int = 10,
        env_index: int = 0,
        save_dir: str | os.PathLike[str] | None = None,
        highlight_units: int | None = 6,
        verbose: int = 1,
    ) -> None:
        super().__init__(verbose)
        is_int = isinstance(picture_freq, (int, np.integer)) and not isinstance(picture_freq, bool)
        if not is_int or picture_freq < 1:
            raise ValueError(f"picture_freq must be a positive number of episodes, got {picture_freq!r}")
        if not isinstance(env_index, (int, np.integer)) or env_index < 0:
            raise ValueError(f"env_index must be a non-negative env index, got {env_index!r}")
        self.picture_freq = int(picture_freq)
        self.env_index = int(env_index)
        self.save_dir = None if save_dir is None else Path(save_dir)
        _check_highlight(highlight_units)
        self.highlight_units = highlight_units
        #: The last pictures drawn, as (H, W, 3) uint8 arrays ("trajectory", "map_units").
        self.last_images: dict[str, np.ndarray] = {}
        #: Their titles, the line drawn above each picture.
        self.last_titles: dict[str, str] = {}
        #: The episode (1-based, of env ``env_index``) the last pictures show; 0 before the first.
        self.last_episode_drawn = 0
        #: Files written, in order.
        self.saved_files: list[Path] = []
        self._logs = False
        self._episode = 0
        self._path: list[tuple[float, float]] = []
        self._failures: list[tuple[float, float]] = []
        self._observations: list[np.ndarray] = []
        self._warned_no_pose = False
        self._env_id = "env"

    def _on_training_start(self) -> None:
        if self.env_index >= self.training_env.num_envs:
            raise ValueError(
                f"env_index={self.env_index} but the training VecEnv has {self.training_env.num_envs} env(s)"
            )
        self._logs = _has_output(self.logger, TENSORBOARD_ONLY)
        if not self._logs and self.save_dir is None and self.verbose > 0:
            warnings.warn(
                "TrajectoryImageCallback: no TensorBoard output (pass tensorboard_log= or the zoo's -tb) and "
                "no save_dir: the pictures are only kept in .last_images",
                stacklevel=2,
            )
        if self.save_dir is not None:
            self.save_dir.mkdir(parents=True, exist_ok=True)
        spec = self.training_env.get_attr("spec", indices=[self.env_index])[0]
        self._env_id = getattr(spec, "id", None) or "env"

    def _on_step(self) -> bool:
        info = self.locals["infos"][self.env_index]
        done = bool(np.asarray(self.locals["dones"])[self.env_index])
        pose = info.get("pose")
        if pose is None:
            if not self._warned_no_pose and self.verbose > 0:
                warnings.warn(
                    "TrajectoryImageCallback: the env reports no info['pose']; no pictures", stacklevel=2
                )
            self._warned_no_pose = True
            return True
        self._path.append((float(pose[0]), float(pose[1])))
        if info.get("failure"):
            self._failures.append(self._path[-1])
        if _itpm(self.model) is not None:
            # The observation sensed at this pose: on the last step the VecEnv has already reset, and the
            # true last observation is in info["terminal_observation"].
            obs = info["terminal_observation"] if done else self.locals["new_obs"][self.env_index]
            self._observations.append(np.asarray(obs, dtype=np.float64).ravel())
        if done:
            self._episode += 1
            if self._episode == 1 or self._episode % self.picture_freq == 0:
                self._log_pictures()
            self._path, self._failures, self._observations = [], [], []
        return True

    def _draw(
        self, paths: list[np.ndarray], points: list[Any] | None, failures: np.ndarray, title: str
    ) -> Any:
        """The picture through the env's ``draw``, with its title, as (H, W, 3) uint8."""
        image = self.training_env.env_method(
            "draw", paths=paths, points=points, failures=failures, title=title, indices=[self.env_index]
        )[0]
        return np.asarray(image, dtype=np.uint8)

    def _log_pictures(self) -> None:
        path = np.asarray(self._path, dtype=np.float64)
        failures = np.asarray(self._failures, dtype=np.float64).reshape(-1, 2)
        self.last_episode_drawn = self._episode
        when = (
            f"{self._env_id}, {type(self.model).__name__}: episode {self._episode} "
            f"(timestep {self.num_timesteps:,})"
        )
        title = f"{when}: the path, {len(failures)} failure(s)"
        self.last_titles = {"trajectory": title}
        self.last_images = {"trajectory": self._draw([path], None, failures, title)}
        itpm = _itpm(self.model)
        if itpm is not None and self._observations:
            positions = np.asarray(itpm.positions)
            points = units_points(path, np.stack(self._observations), positions, self.highlight_units)
            title = f"{when}: each point coloured by the map unit in charge (figure 1)"
            self.last_titles["map_units"] = title
            self.last_images["map_units"] = self._draw([path], points, failures, title)
        if self._logs:
            records = {
                f"pictures/{name}": (Image(image, "HWC"), TENSORBOARD_ONLY)
                for name, image in self.last_images.items()
            }
            _write_now(self.logger, records, self.num_timesteps)
        if self.save_dir is not None:
            import imageio.v3 as iio

            for name, image in self.last_images.items():
                file = self.save_dir / f"{name}_{self._episode:04d}.png"
                iio.imwrite(file, image)
                self.saved_files.append(file)
