"""The built-in reflexes ("safe", "paper"): action types, behaviours, reflex-only episodes in both rooms."""

from __future__ import annotations

import inspect
import pickle

import gymnasium as gym
import numpy as np
import pytest
from wallfollow import PaperReflex, WallFollowingReflex
from wallfollow.reflex import PAPER_DISTANCES


def observation(default: float = 2.4, **sectors: float) -> np.ndarray:
    """d_i = 1 / (1 + dist_i) from sector distances [m], e.g. observation(s4=0.8)."""
    dist = np.full(16, default)
    for key, value in sectors.items():
        dist[int(key[1:])] = value
    return (1.0 / (1.0 + dist)).astype(np.float32)


LEFT = WallFollowingReflex(continuous=False)


@pytest.mark.parametrize(
    "sectors,index,why",
    [
        ({"s4": 0.8}, 2, "in the middle of the lane, parallel: straight"),
        (
            {"s4": 0.8, "s0": 0.9},
            4,
            "avoid-obstacle: a wall ahead, turn hard right (away from the left wall)",
        ),
        ({"s4": 0.8, "s1": 0.95}, 4, "avoid-obstacle: a wall ahead on the followed side"),
        ({"s4": 0.55}, 4, "track-boundary: very close to the left wall, hard right"),
        ({"s4": 0.63}, 3, "track-boundary: close to the left wall, 15° right"),
        ({"s12": 0.55}, 0, "track-boundary: very close on the right, hard left"),
        ({"s4": 0.97}, 1, "track-boundary: far from the left wall, 15° left"),
        ({"s4": 1.05}, 0, "track-boundary: farther, hard left"),
        ({"s2": 1.0}, 2, "far, but the wall is ahead on the left: approaching already"),
        ({"s7": 1.0}, 0, "far, the wall behind on the left: turn round towards it"),
        ({"s3": 0.8}, 3, "in the lane, converging on the wall: 15° right"),
        ({"s6": 0.8}, 1, "in the lane, diverging from the wall: 15° left"),
        ({"s6": 0.85, "s12": 0.75}, 1, "furniture nearer on the right: still tracks the left wall"),
        ({"s12": 0.75, "s6": 2.0}, 0, "the followed wall far behind on the left: turn round towards it"),
    ],
)
def test_reflex_behaviours(sectors, index, why):
    assert LEFT(observation(**sectors)) == index, why


@pytest.mark.parametrize("sectors", [{"s4": 0.8, "s0": 0.9}, {"s4": 0.55}, {"s4": 0.97}, {"s3": 0.8}])
def test_right_wall_following_is_the_mirror_image(sectors):
    right = WallFollowingReflex(continuous=False, follow_side="right")
    mirrored = {f"s{(16 - int(k[1:])) % 16}": v for k, v in sectors.items()}
    assert right(observation(**mirrored)) == 4 - LEFT(observation(**sectors))


def test_action_types_single_and_batched():
    obs = np.stack([observation(s4=0.8), observation(s4=0.55), observation(s4=1.05)])
    box = WallFollowingReflex(continuous=True)
    single = box(obs[1])
    assert single.dtype == np.float32 and single.shape == (1,) and single[0] == 1.0
    batch = box(obs)
    assert batch.dtype == np.float32 and batch.shape == (3, 1)
    assert batch[:, 0].tolist() == [0.0, 1.0, -1.0]
    disc = WallFollowingReflex(continuous=False)
    assert type(disc(obs[0])) is int and disc(obs[0]) == 2
    idx = disc(obs)
    assert idx.dtype == np.int64 and idx.tolist() == [2, 4, 0]
    # batched and single agree
    assert [disc(o) for o in obs] == idx.tolist()


def test_box_actions_scale_with_max_steer():
    reflex = WallFollowingReflex(continuous=True, max_steer_deg=60.0)
    assert reflex(observation(s4=0.55))[0] == 0.5  # 30° of a 60° range


def test_get_params_rebuilds_and_pickles():
    reflex = WallFollowingReflex(continuous=False, follow_side="right", avoid_distance=1.2)
    params = reflex.get_params()
    assert all(isinstance(v, bool | int | float | str) for v in params.values())
    assert WallFollowingReflex(**params) == reflex
    assert pickle.loads(pickle.dumps(reflex)) == reflex
    assert reflex != WallFollowingReflex(continuous=False)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"follow_side": "up"}, "follow_side"),
        ({"avoid_distance": -1.0}, "avoid_distance"),
        ({"near_distance": 1.0, "far_distance": 0.9}, "near_distance < far_distance"),
    ],
)
def test_bad_reflex_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        WallFollowingReflex(**kwargs)


@pytest.mark.parametrize("shape", [(15,), (2, 17), (2, 3, 16)])
def test_bad_observation_shapes(shape):
    with pytest.raises(ValueError, match="shape \\(16,\\) or a batch \\(n, 16\\)"):
        LEFT(np.zeros(shape))


PAPER = PaperReflex(continuous=False)


@pytest.mark.parametrize(
    "sectors,index,why",
    [
        ({"s4": 0.8}, 2, "in the lane: straight"),
        ({"s4": 0.8, "s0": 0.8}, 4, "avoid-obstacle: a wall ahead, turn hard right"),
        ({"s4": 0.8, "s15": 0.8}, 4, "avoid-obstacle: ahead on the right counts as ahead"),
        ({"s4": 0.55}, 3, "too close to the left wall: 15° right"),
        ({"s12": 0.55}, 1, "too close on the right: 15° left"),
        ({"s8": 0.55}, 3, "too close behind: 15° away from the followed side"),
        ({"s4": 1.05}, 1, "too far (r > far): 15° towards the followed side"),
        ({"s4": 1.05, "s6": 1.02}, 1, "far whatever the heading"),
    ],
)
def test_paper_reflex_rules(sectors, index, why):
    assert PAPER(observation(**sectors)) == index, why


@pytest.mark.parametrize("sectors", [{"s4": 0.8, "s0": 0.8}, {"s4": 0.55}, {"s12": 0.55}, {"s4": 1.05}])
def test_paper_reflex_right_wall_is_the_mirror_image(sectors):
    right = PaperReflex(continuous=False, follow_side="right")
    mirrored = {f"s{(16 - int(k[1:])) % 16}": v for k, v in sectors.items()}
    assert right(observation(**mirrored)) == 4 - PAPER(observation(**sectors))


def test_paper_reflex_rebuilds_pickles_and_batches():
    reflex = PaperReflex(continuous=True, near_distance=0.6)
    assert PaperReflex(**reflex.get_params()) == reflex
    assert pickle.loads(pickle.dumps(reflex)) == reflex
    assert reflex != PaperReflex(continuous=True) and reflex != WallFollowingReflex(continuous=True)
    obs = np.stack([observation(s4=0.8), observation(s4=0.55), observation(s12=0.55)])
    assert reflex(obs)[:, 0].tolist() == [0.0, 0.5, -0.5]
    with pytest.raises(ValueError, match="near_distance < far_distance"):
        PaperReflex(near_distance=1.0, far_distance=0.9)
    with pytest.raises(ValueError, match="avoid_distance"):
        PaperReflex(avoid_distance=float("nan"))


def test_the_constructors_signatures_are_their_tables():
    # as the constructors were written out before the tables (wallfollow.reflex._Reflex._DEFAULTS)
    common = "continuous: 'bool' = True, follow_side: 'str' = 'left', max_steer_deg: 'float' = 30.0"
    assert str(inspect.signature(PaperReflex)) == (
        f"({common}, avoid_distance: 'float' = 0.85, near_distance: 'float' = 0.58, "
        "far_distance: 'float' = 1.0) -> 'None'"
    )
    assert str(inspect.signature(WallFollowingReflex)) == (
        f"({common}, avoid_distance: 'float' = 1.0, hard_near_distance: 'float' = 0.58, "
        "near_distance: 'float' = 0.68, far_distance: 'float' = 0.92, hard_far_distance: 'float' = 1.02) "
        "-> 'None'"
    )
    reflex = PaperReflex(False, "right", 20.0, 0.9)
    assert reflex.kernel_args() == (-1, 0.9, 0.58, 1.0) and reflex.max_steer_deg == 20.0
    with pytest.raises(
        TypeError, match=r"PaperReflex\(\) got an unexpected keyword argument 'hard_near_distance'"
    ):
        PaperReflex(hard_near_distance=0.5)
    with pytest.raises(ValueError, match="need hard_near_distance <= near_distance"):
        WallFollowingReflex(hard_near_distance=0.7)


def test_paper_reflex_defaults_are_the_recorded_calibration():
    # benchmarks/scripts/reflex_calibration.py chose them; its results file names the same choice
    from pathlib import Path

    assert (PAPER.avoid_distance, PAPER.near_distance, PAPER.far_distance) == PAPER_DISTANCES
    text = (Path(__file__).parent.parent / "benchmarks" / "results" / "reflex_calibration.md").read_text()
    avoid, near, far = PAPER_DISTANCES
    assert f"avoid / near / far = {avoid} / {near} / {far} m** (matches the shipped default)" in text


# Reflex-only episodes (seeds 0..29, 250 steps): no collision ever; failures within a range that the
# 100-episode benchmark (benchmarks/scripts/reflex_baseline.py) brackets with room to spare. The v1 ids run
# the "paper" reflex (7.6 ± 2.8 failures in the room, heavy-tailed 26.6 ± 37 in the furnished room), the
# v0 ids the "safe" one.
EPISODE_RANGES = {
    "WallFollowing-v1": (4.0, 10.0),
    "WallFollowingDiscrete-v1": (4.0, 10.0),
    "WallFollowingFurnished-v1": (5.0, 60.0),
    "WallFollowingFurnishedDiscrete-v1": (5.0, 60.0),
    "WallFollowing-v0": (0.05, 3.0),
    "WallFollowingFurnishedDiscrete-v0": (1.0, 25.0),
}


@pytest.mark.filterwarnings("ignore:.*is out of date")
@pytest.mark.parametrize("env_id", list(EPISODE_RANGES))
def test_reflex_only_episodes_follow_the_walls_safely(env_id):
    env = gym.make(env_id)
    failures = []
    for seed in range(30):
        _, info = env.reset(seed=seed)
        for _ in range(250):
            _, _, _, _, info = env.step(info["reflex_action"])
            assert info["true_distance"] > env.unwrapped.robot.radius
        assert info["collisions"] == 0
        failures.append(info["failures"])
    lo, hi = EPISODE_RANGES[env_id]
    assert lo <= np.mean(failures) <= hi, failures


def test_the_envs_reflex_sits_in_its_lane():
    from wallfollow import WallFollowingEnv

    # the paper's lane: exactly the defaults
    assert WallFollowingEnv(sensing="ideal").reflex == PaperReflex(continuous=True)
    assert WallFollowingEnv(sensing="ideal", reflex="safe").reflex == WallFollowingReflex(continuous=True)
    paper = WallFollowingEnv(sensing="ideal", r_minus=0.4, r_plus=1.6).reflex.get_params()
    assert paper["near_distance"] == pytest.approx(0.4 + 1.2 * (0.58 - 0.5) / 0.6)
    assert paper["far_distance"] == pytest.approx(0.4 + 1.2 * (1.0 - 0.5) / 0.6)
    wide = WallFollowingEnv(sensing="ideal", r_minus=0.4, r_plus=1.6, continuous=False, reflex="safe").reflex
    p = wide.get_params()
    assert (
        0.4 < p["hard_near_distance"] < p["near_distance"] < p["far_distance"] < p["hard_far_distance"] < 1.6
    )
    assert p["near_distance"] == pytest.approx(0.4 + 0.3 * 1.2)
    assert p["avoid_distance"] == pytest.approx(1.6 - 1.2 / 6)


@pytest.mark.parametrize("follow_side,sign", [("left", -1.0), ("right", 1.0)])
def test_the_reflex_robot_runs_clockwise_with_the_wall_on_its_left(follow_side, sign):
    # the paper's robot runs clockwise around the room (its figure 6): the wall on its left
    env = gym.make("WallFollowing-v1", follow_side=follow_side)
    _, info = env.reset(seed=0)
    centre = np.array([4.0, 3.0])  # [m] inside the room's free middle
    angles = [np.arctan2(*(np.array(info["pose"][:2]) - centre)[::-1])]
    for _ in range(250):
        _, _, _, _, info = env.step(info["reflex_action"])
        assert info["collisions"] == 0
        angles.append(np.arctan2(*(np.array(info["pose"][:2]) - centre)[::-1]))
    swept = np.sum(np.angle(np.exp(1j * np.diff(angles))))  # [rad] total angle swept around the centre
    assert sign * swept > np.pi  # more than half a lap, in the expected direction
