"""TensorBoard output, read back with tensorboard's own event reader.

CAQ and a baseline trained by the zoo with one ``-tb`` folder land under it (one TensorBoard view);
the per-episode scalars, the hyperparameters and the pictures are there; the callbacks also work from
Python, for CAQ and for an SB3 baseline without a map.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import DQN
from stable_baselines3.common.logger import Image, KVWriter, Logger
from stable_baselines3.common.monitor import Monitor
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from sb3_cq import ContinuousActionQ
from sb3_cq.tools.callbacks import (
    HIGHLIGHT_COLORS,
    OTHER_UNITS_COLOR,
    EpisodeMetricsCallback,
    TrajectoryImageCallback,
    unit_colors,
    units_points,
)
from sb3_cq.zoo import main

EPISODE_SCALARS = {
    "episode/reward",
    "episode/length",
    "episode/failures",
    "episode/steer_deg",
    "episode/collisions",
}
MAP_SCALARS = {"episode/units_created", "episode/map_units", "episode/map_edges"}


def _events(run_dir: Path) -> EventAccumulator:
    accumulator = EventAccumulator(str(run_dir), size_guidance={"scalars": 0, "images": 0, "tensors": 0})
    accumulator.Reload()
    return accumulator


def _run_dirs(root: Path) -> dict[str, Path]:
    """Each TensorBoard run under ``root`` (a folder holding event files), by its path relative to root."""
    return {
        str(path.parent.relative_to(root)): path.parent
        for path in sorted(root.rglob("events.out.tfevents.*"))
    }


@pytest.fixture(scope="module")
def zoo_runs(tmp_path_factory) -> tuple[Path, dict[str, Path]]:
    """CAQ on WallFollowing-v1 and DQN on WallFollowingDiscrete-v1 by the zoo, both with ``-tb root``."""
    tmp = tmp_path_factory.mktemp("zoo_tb")
    root = tmp / "runs"
    for algo, env_id in (("caq", "WallFollowing-v1"), ("dqn", "WallFollowingDiscrete-v1")):
        main(
            [
                *("train", "--algo", algo, "--env", env_id, "-n", "600", "--seed", "1", "--eval-freq", "-1"),
                *("-f", str(tmp / "logs"), "-tb", str(root)),
            ]
        )
    return root, _run_dirs(root)


def test_caq_and_baseline_land_under_one_log_dir(zoo_runs):
    _root, runs = zoo_runs
    assert len(runs) == 2, runs
    envs = sorted(name.split("/")[0] for name in runs)
    assert envs == ["WallFollowing-v1", "WallFollowingDiscrete-v1"]
    assert any(name.startswith("WallFollowingDiscrete-v1/DQN") for name in runs)


@pytest.mark.parametrize("algo", ["caq", "dqn"])
def test_scalars_text_and_images_exist(zoo_runs, algo):
    _, runs = zoo_runs
    run = next(
        path for name, path in runs.items() if (name.split("/")[0] == "WallFollowing-v1") == (algo == "caq")
    )
    events = _events(run)
    tags = events.Tags()
    expected = EPISODE_SCALARS | (MAP_SCALARS if algo == "caq" else set())
    assert expected <= set(tags["scalars"]), expected - set(tags["scalars"])
    if algo == "caq":
        assert {"itpm/n_units", "rollout/ep_failures_mean", "rollout/ep_steer_mean"} <= set(tags["scalars"])
    # 600 steps: episodes end at 250 and 500, one point each, at the step they ended.
    failures = events.Scalars("episode/failures")
    assert [point.step for point in failures] == [250, 500]
    assert all(point.value >= 0 for point in failures)
    steer = events.Scalars("episode/steer_deg")
    assert all(point.value > 0 for point in steer), "a 250-step episode steers"
    # The hyperparameters, as a text table and as hparams.
    assert "hyperparameters/text_summary" in tags["tensors"]
    text = events.Tensors("hyperparameters/text_summary")[0].tensor_proto.string_val[0].decode()
    assert "| gamma | 0.95 |" in text
    hparams = events.PluginTagToContent("hparams")
    assert {"_hparams_/experiment", "_hparams_/session_start_info"} <= set(hparams)
    assert (b"receptive_field" if algo == "caq" else b"target_update_interval") in hparams[
        "_hparams_/session_start_info"
    ]
    # Pictures after episode 1 (and every 10th): the trajectory, and the map's units for CAQ.
    images = {"pictures/trajectory"} | ({"pictures/map_units"} if algo == "caq" else set())
    assert images <= set(tags["images"]), tags["images"]
    picture = events.Images("pictures/trajectory")[0]
    assert picture.step == 250 and picture.width > 100 and picture.height > 100


@pytest.mark.parametrize("algo", ["caq", "dqn"])
def test_callbacks_from_python(tmp_path, algo):
    env_id = "WallFollowing-v1" if algo == "caq" else "WallFollowingDiscrete-v1"
    import wallfollow  # noqa: F401

    env = Monitor(gym.make(env_id), info_keywords=("failures", "collisions", "steer_total_deg"))
    if algo == "caq":
        model = ContinuousActionQ("ITPMPolicy", env, seed=0, tensorboard_log=str(tmp_path))
    else:
        # No gradient step within 750 steps: the callbacks do not need DQN to learn.
        model = DQN("MlpPolicy", env, seed=0, learning_starts=1000, tensorboard_log=str(tmp_path))
    metrics = EpisodeMetricsCallback()
    pictures = TrajectoryImageCallback(picture_freq=2, save_dir=tmp_path / "png")
    model.learn(750, callback=[metrics, pictures])
    assert [row["timesteps"] for row in metrics.episodes] == [250, 500, 750]
    assert all(row["length"] == 250 for row in metrics.episodes)
    for row in metrics.episodes:
        assert {"reward", "failures", "collisions", "steer_deg"} <= set(row)
        # The paper's reward (section 4): +0.1 for in-lane straight steps, -3 per failure, 0 otherwise.
        failures, length = row["failures"], row["length"]
        assert -3.0 * failures - 1e-6 <= row["reward"] <= 0.1 * (length - failures) - 3.0 * failures + 1e-6
    if algo == "caq":
        assert sum(row["units_created"] for row in metrics.episodes) == metrics.episodes[-1]["map_units"] > 0
    # Episodes 1 and 2 drawn (1, then every 2nd), as files too.
    assert pictures.last_episode_drawn == 2
    names = sorted(path.name for path in pictures.saved_files)
    expected = ["trajectory_0001.png", "trajectory_0002.png"]
    if algo == "caq":
        expected += ["map_units_0001.png", "map_units_0002.png"]
    assert names == sorted(expected)
    image = pictures.last_images["trajectory"]
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    runs = _run_dirs(tmp_path)
    assert len(runs) == 1
    assert "pictures/trajectory" in _events(next(iter(runs.values()))).Tags()["images"]


def test_units_points_groups_the_path_by_the_nearest_unit():
    units = np.array([[0.0, 0.0], [1.0, 1.0]])
    observations = np.array([[0.1, 0.0], [0.9, 1.0], [0.2, 0.1], [0.6, 0.7]])
    xy = np.arange(8.0).reshape(4, 2)
    groups = units_points(xy, observations, units)
    colors = unit_colors(2)
    assert len(groups) == 2
    np.testing.assert_array_equal(groups[0][0], xy[[0, 2]])
    np.testing.assert_array_equal(groups[1][0], xy[[1, 3]])
    assert [color for _, color in groups] == colors
    assert len(set(unit_colors(50))) == 50
    assert units_points(xy, observations, np.zeros((0, 2))) == []


def test_units_points_highlights_the_most_active_units():
    units = np.array([[0.0], [1.0], [2.0]])
    observations = np.array([[0.1], [1.9], [2.1], [1.1], [2.0]])  # unit 2 at 3 points, units 0, 1 at 1
    xy = np.arange(10.0).reshape(5, 2)
    groups = units_points(xy, observations, units, highlight=2)
    # Grey first (drawn below), then by rank: unit 2, then unit 0 (ties by unit number).
    assert [color for _, color in groups] == [OTHER_UNITS_COLOR, HIGHLIGHT_COLORS[0], HIGHLIGHT_COLORS[1]]
    np.testing.assert_array_equal(groups[0][0], xy[[3]])
    np.testing.assert_array_equal(groups[1][0], xy[[1, 2, 4]])
    np.testing.assert_array_equal(groups[2][0], xy[[0]])


@pytest.mark.parametrize("bad", [0, 10, True, 2.0])
def test_highlight_must_be_a_small_count(bad):
    with pytest.raises(ValueError, match=r"highlight must be None or 1\.\.9 units"):
        TrajectoryImageCallback(highlight_units=bad)


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, "10"])
def test_picture_freq_must_be_a_positive_int(bad):
    with pytest.raises(ValueError, match="picture_freq must be a positive number of episodes"):
        TrajectoryImageCallback(picture_freq=bad)


def test_env_index_beyond_the_vecenv_is_named(tmp_path):
    import wallfollow  # noqa: F401

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0)
    with pytest.raises(ValueError, match="env_index=3 but the training VecEnv has 1 env"):
        model.learn(10, callback=TrajectoryImageCallback(env_index=3))


def test_without_tensorboard_the_callbacks_warn_and_keep_records():
    import wallfollow  # noqa: F401

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0)
    metrics, pictures = EpisodeMetricsCallback(), TrajectoryImageCallback(picture_freq=1)
    with pytest.warns(UserWarning, match="no TensorBoard output"):
        model.learn(250, callback=[metrics, pictures])
    assert len(metrics.episodes) == 1
    assert set(pictures.last_images) == {"trajectory", "map_units"}


def test_hyperparameters_are_plain_values():
    import wallfollow  # noqa: F401

    from sb3_cq.tools.callbacks import hyperparameters

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", learning_rate=lambda p: 0.05 * p)
    params = hyperparameters(model)
    assert params["algo"] == "ContinuousActionQ"
    assert params["learning_rate"] == pytest.approx(0.05)  # a schedule: its value at the start
    assert params["receptive_field"] == 0.2 and params["action_mode"] == "continuous"
    assert all(isinstance(value, (bool, int, float, str)) for value in params.values())
    assert "env" not in params and "seed" not in params


def test_each_logger_output_gets_what_fits_it(tmp_path, capsys):
    """Through SB3's logger: TensorBoard gets scalars, text, hparams and images; CSV and JSON the
    per-episode scalars only (no image blobs, no text table); stdout no per-episode table."""
    import json
    import warnings

    import pandas as pd
    import wallfollow  # noqa: F401
    from stable_baselines3.common.logger import configure

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0)
    model.set_logger(configure(str(tmp_path), ["stdout", "csv", "json", "tensorboard"]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. SB3's "Tried to write empty key-value dict"
        model.learn(500, callback=[EpisodeMetricsCallback(), TrajectoryImageCallback(picture_freq=1)])
    csv = pd.read_csv(tmp_path / "progress.csv")
    assert EPISODE_SCALARS | MAP_SCALARS <= set(csv.columns)
    not_for_csv = ("pictures/", "hyperparameters", "hparams")
    assert not [column for column in csv.columns if column.startswith(not_for_csv)]
    assert csv["episode/failures"].notna().sum() == 2  # one row per episode
    lines = [json.loads(line) for line in (tmp_path / "progress.json").read_text().splitlines()]
    assert sum("episode/failures" in line for line in lines) == 2
    assert not [key for line in lines for key in line if key.startswith(("pictures/", "hyperparameters"))]
    assert "episode/" not in capsys.readouterr().out
    (run,) = _run_dirs(tmp_path).values()
    tags = _events(run).Tags()
    assert {"pictures/trajectory", "pictures/map_units"} <= set(tags["images"])
    assert [image.step for image in _events(run).Images("pictures/trajectory")] == [250, 500]
    assert "hyperparameters/text_summary" in tags["tensors"]
    assert [point.step for point in _events(run).Scalars("episode/reward")] == [250, 500]


def test_the_algorithms_own_records_wait_for_its_own_dump(tmp_path):
    """The callbacks write their records at the episode end without flushing the algorithm's: DQN
    records rollout/exploration_rate at every step and dumps every 4 episodes (its log_interval)."""
    import wallfollow  # noqa: F401

    model = DQN(
        "MlpPolicy", "WallFollowingDiscrete-v1", seed=0, learning_starts=2000, tensorboard_log=str(tmp_path)
    )
    model.learn(1000, callback=[EpisodeMetricsCallback(), TrajectoryImageCallback(picture_freq=1)])
    (run,) = _run_dirs(tmp_path).values()
    events = _events(run)
    assert [point.step for point in events.Scalars("episode/failures")] == [250, 500, 750, 1000]
    assert [point.step for point in events.Scalars("rollout/exploration_rate")] == [1000]


class _RecordingWriter(KVWriter):
    """A test logger output (a format SB3 does not ship: it gets every record): keeps what is written."""

    def __init__(self) -> None:
        self.written: list[tuple[int, dict]] = []

    def write(self, key_values, key_excluded, step=0) -> None:
        self.written.append((step, dict(key_values)))

    def close(self) -> None:
        pass


def test_the_pictures_are_logged_titled_with_the_env_episode_and_timestep():
    import wallfollow  # noqa: F401
    from wallfollow.rendering import CAPTION_PX, FAILURE, caption

    model = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0)
    writer = _RecordingWriter()
    model.set_logger(Logger(folder=None, output_formats=[writer]))
    metrics, pictures = EpisodeMetricsCallback(), TrajectoryImageCallback(picture_freq=2)
    model.learn(500, callback=[metrics, pictures])
    logged = {
        (step, key): value.image
        for step, values in writer.written
        for key, value in values.items()
        if isinstance(value, Image)
    }
    assert set(logged) == {
        (step, f"pictures/{name}") for step in (250, 500) for name in ("trajectory", "map_units")
    }
    failures = metrics.episodes[1]["failures"]
    # the per-episode scalars reach that output too
    assert [values["episode/failures"] for _, values in writer.written if "episode/failures" in values] == [
        row["failures"] for row in metrics.episodes
    ]
    when = "WallFollowing-v1, ContinuousActionQ: episode 2 (timestep 500)"
    assert pictures.last_titles == {
        "trajectory": f"{when}: the path, {failures} failure(s)",
        "map_units": f"{when}: each point coloured by the map unit in charge (figure 1)",
    }
    for name, title in pictures.last_titles.items():
        image = logged[(500, f"pictures/{name}")]
        np.testing.assert_array_equal(image, pictures.last_images[name])
        # The title strip is the one caption() draws for that text, above the env's picture.
        np.testing.assert_array_equal(image[:CAPTION_PX], caption(image[CAPTION_PX:], title)[:CAPTION_PX])
        # The episode's failures are drawn as rings (and keyed in the legend).
        assert failures > 0 and np.all(image == FAILURE, axis=-1).sum() > 20
