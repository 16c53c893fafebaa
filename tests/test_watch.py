"""``python -m sb3_cq.tools.watch``: one episode of a saved model, to a window or to a GIF/MP4/PNG file."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest
from stable_baselines3 import DQN

from sb3_cq import ContinuousActionQ
from sb3_cq.tools.watch import algorithm_of, main


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    import wallfollow  # noqa: F401

    folder = tmp_path_factory.mktemp("models")
    caq = ContinuousActionQ("ITPMPolicy", "WallFollowing-v1", seed=0)
    caq.learn(300)
    caq.save(folder / "caq.zip")
    dqn = DQN("MlpPolicy", "WallFollowingDiscrete-v1", seed=0, learning_starts=1000)
    dqn.save(folder / "dqn.zip")
    return folder


def test_the_algorithm_is_read_from_the_file(models, tmp_path):
    assert algorithm_of(models / "caq.zip") == "caq"
    assert algorithm_of(models / "dqn.zip") == "dqn"
    (tmp_path / "junk.zip").write_bytes(b"not a zip")
    assert algorithm_of(tmp_path / "junk.zip") is None


@pytest.mark.parametrize(("suffix", "units"), [(".gif", True), (".png", False), (".mp4", False)])
def test_writes_one_episode(models, tmp_path, capsys, suffix, units):
    output = tmp_path / f"episode{suffix}"
    args = [str(models / "caq.zip"), "--output", str(output), "--steps", "12", "--seed", "2"]
    assert main([*args, "--units"] if units else args) == output
    out = capsys.readouterr().out
    assert "caq on WallFollowing-v1, seed 2: 12 steps" in out and f"wrote {output}" in out
    if suffix == ".png":  # a strip of 8 frames in two rows
        strip = iio.imread(output)
        assert strip.ndim == 3 and strip.shape[1] > 2 * strip.shape[0]
    else:
        frames = iio.imread(output, index=None)
        assert len(frames) >= 12 if suffix == ".gif" else len(frames) > 0
        assert frames[-1].std() > 0, "the last frame is blank"


def test_the_algorithms_are_rl_zoos_table(models, tmp_path, capsys):
    """watch reads RL Zoo's ALGOS (caq registered as sb3_cq.zoo does): an sb3-contrib model works too."""
    import rl_zoo3
    from sb3_contrib import QRDQN

    from sb3_cq.tools.watch import algorithms

    assert algorithms() is rl_zoo3.ALGOS and algorithms()["caq"] is ContinuousActionQ
    qrdqn = QRDQN("MlpPolicy", "WallFollowingDiscrete-v1", seed=0, learning_starts=1000)
    qrdqn.save(tmp_path / "qrdqn.zip")
    assert algorithm_of(tmp_path / "qrdqn.zip") == "qrdqn"
    main([str(tmp_path / "qrdqn.zip"), "--output", str(tmp_path / "q.png"), "--steps", "3"])
    assert "qrdqn on WallFollowingDiscrete-v1, seed 0: 3 steps" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main([str(models / "caq.zip"), "--algo", "nonesuch"])
    err = capsys.readouterr().err
    assert "invalid choice: 'nonesuch'" in err and "'qrdqn'" in err


def test_headless_default_is_a_gif_named_after_the_model(models, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    written = main([str(models / "dqn.zip"), "--steps", "5"])
    assert written is not None and written.as_posix() == "watch_output/dqn.gif"
    assert len(iio.imread(tmp_path / written, index=None)) == 5


def test_the_env_follows_the_action_space(models, tmp_path, capsys):
    main([str(models / "dqn.zip"), "--output", str(tmp_path / "d.png"), "--steps", "3"])
    assert "dqn on WallFollowingDiscrete-v1" in capsys.readouterr().out
    furnished = ["--env", "WallFollowingFurnishedDiscrete-v1"]
    main([str(models / "dqn.zip"), "--output", str(tmp_path / "f.png"), "--steps", "3", *furnished])
    assert "dqn on WallFollowingFurnishedDiscrete-v1" in capsys.readouterr().out


def test_units_need_a_map(models, tmp_path):
    with pytest.raises(ValueError, match="--units needs a model with a map"):
        main([str(models / "dqn.zip"), "--output", str(tmp_path / "x.gif"), "--units", "--steps", "2"])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["missing.zip"], "model file not found: missing.zip"),
        (["{caq}", "--output", "x.avi"], "--output must end in .gif, .mp4, .png, got 'x.avi'"),
        (["{caq}", "--steps", "0"], "--steps must be positive, got 0"),
        (["{caq}", "--fps", "0"], "--fps must be positive, got 0"),
        (["{caq}", "--render", "human", "--output", "x.gif"], "--output writes a file"),
    ],
)
def test_bad_arguments_are_named(models, capsys, args, message):
    with pytest.raises(SystemExit) as error:
        main([arg.format(caq=models / "caq.zip") for arg in args])
    assert error.value.code == 2
    assert message in capsys.readouterr().err


def test_frames_show_the_path(models, tmp_path):
    """Later frames carry the trail drawn so far: they differ from the first beyond the robot's disc."""
    output = tmp_path / "trail.gif"
    main([str(models / "caq.zip"), "--output", str(output), "--steps", "30"])
    frames = iio.imread(output, index=None)
    changed = np.any(frames[0] != frames[-1], axis=-1).mean()
    assert changed > 0.001
