"""Every picture carries its key: a legend and a 1 m scale bar in the env's top view, failure points as
rings with their own legend entry, a title line from ``draw(title=...)`` / ``caption`` (watch's frames:
the step number; the demo's and TensorBoard's pictures: what they show, when)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from wallfollow.rendering import CAPTION_PX, FAILURE, INFRARED, MARGIN, PIXELS_PER_M, SONAR, TEXT, caption

from sb3_cq.tools.callbacks import HIGHLIGHT_COLORS, OTHER_UNITS_COLOR


@pytest.fixture(scope="module")
def env():
    import wallfollow  # noqa: F401

    env = gym.make("WallFollowing-v1", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(1, dtype=np.float32))
    return env.unwrapped


def _dark(image: np.ndarray) -> np.ndarray:
    return np.all(np.abs(image.astype(int) - TEXT) < 60, axis=-1)


def test_the_scale_bar_is_one_metre_long(env):
    image = env.draw()
    # The bar: a dark horizontal run in the bottom margin, from the arena's left edge, 1 m long.
    rows = _dark(image[-MARGIN + 4 :, : MARGIN + 2 * round(PIXELS_PER_M)])  # below the wall line
    longest = max(int(np.diff(np.flatnonzero(np.diff(np.r_[0, row, 0]))).max(initial=0)) for row in rows)
    assert abs(longest - round(PIXELS_PER_M)) <= 2, longest


def test_the_legend_names_the_marks_drawn(env):
    plain = env.draw()
    path = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.5]])
    grey, blue = (190, 190, 190), (31, 119, 180)
    keyed = env.draw(paths=[path], points=[(path[:1], grey), (path[1:], blue)])
    panel = slice(plain.shape[1] - 160, plain.shape[1])
    text_rows = lambda image: np.flatnonzero(_dark(image[:, panel]).any(axis=1))  # noqa: E731
    # The path and the units' entries add legend rows under the grid's caption.
    assert text_rows(keyed).max() > text_rows(plain).max() + 2 * 12
    assert _dark(plain[:, panel]).sum() > 300  # the grid's caption and the sensors' entries


def test_caption_puts_a_title_line_above(env):
    image = env.draw()
    titled = caption(image, "ContinuousActionQ, seed 0: step 5, 0 failures")
    assert titled.shape == (image.shape[0] + CAPTION_PX, image.shape[1], 3)
    np.testing.assert_array_equal(titled[CAPTION_PX:], image)
    assert _dark(titled[:CAPTION_PX]).sum() > 100  # the text is drawn
    assert not _dark(caption(image, "")[:CAPTION_PX]).any()


def test_a_title_is_drawn_above_the_picture(env):
    image = env.draw()
    titled = env.draw(title="WallFollowing-v1: episode 3")
    np.testing.assert_array_equal(titled, caption(image, "WallFollowing-v1: episode 3"))
    other = env.draw(title="WallFollowing-v1: episode 4")
    assert not np.array_equal(titled[:CAPTION_PX], other[:CAPTION_PX])  # the text itself is drawn
    np.testing.assert_array_equal(titled[CAPTION_PX:], other[CAPTION_PX:])


def _failure_pixels(image: np.ndarray) -> np.ndarray:
    return np.all(image == FAILURE, axis=-1)


def test_failure_points_are_rings_with_their_own_legend_entry(env):
    path = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.5]])
    failures = np.array([[2.0, 1.0]])
    plain = env.draw(paths=[path])
    failed = env.draw(paths=[path], failures=failures)
    panel = slice(plain.shape[1] - 160, plain.shape[1])
    arena = slice(0, plain.shape[1] - 160)
    # Not otherwise: no failure mark, no legend entry, with no failures or an empty set of them.
    assert not _failure_pixels(plain).any()
    np.testing.assert_array_equal(env.draw(paths=[path], failures=np.zeros((0, 2))), plain)
    # A ring around the failure point (its centre left as it was), and a ring in the legend.
    col, row = env._renderer.to_px(2.0, 1.0)
    ring = _failure_pixels(failed[row - 8 : row + 9, col - 8 : col + 9])
    assert ring.sum() > 20 and not ring[8, 8]
    assert _failure_pixels(failed[:, arena]).sum() == ring.sum()
    assert _failure_pixels(failed[:, panel]).sum() > 20
    text_rows = lambda image: np.flatnonzero(_dark(image[:, panel]).any(axis=1))  # noqa: E731
    assert text_rows(failed).max() > text_rows(plain).max() + 8  # one more legend row, with its label
    # Told apart from the sonar and infrared returns (crosses) and the map units (filled dots).
    assert FAILURE not in (SONAR, INFRARED, *HIGHLIGHT_COLORS, OTHER_UNITS_COLOR)
