"""The Gymnasium/SB3 contract of every wallfollow id: checkers, info, seeding, pickling, bad input."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
import wallfollow
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.monitor import Monitor
from wallfollow import ENV_IDS, PaperReflex, WallFollowingEnv

IDS = list(ENV_IDS)
INFO_TYPES = {
    "failure": bool,
    "collision": bool,
    "steer_deg": float,
    "distance": float,
    "true_distance": float,
    "failures": int,
    "collisions": int,
    "steer_total_deg": float,
    "pose": tuple,
}


def rollout(env, seed, n=60):
    obs, info = env.reset(seed=seed)
    out = [obs]
    for _ in range(n):
        obs, z, _terminated, _truncated, info = env.step(info["reflex_action"])
        out.append(obs)
        out.append(np.array([z, *info["pose"]]))
    return np.concatenate([np.ravel(o) for o in out])


@pytest.mark.parametrize("env_id", IDS)
def test_checkers_pass_without_warnings(env_id, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # gymnasium's checker also opens the "human" mode
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id)
        gym_check_env(env.unwrapped)
        sb3_check_env(gym.make(env_id))
        sb3_check_env(env.unwrapped)


@pytest.mark.parametrize("env_id", IDS)
def test_registration(env_id):
    env = gym.make(f"wallfollow:{env_id}")
    assert env.spec.max_episode_steps == 250
    assert isinstance(env.unwrapped, WallFollowingEnv)
    assert env.unwrapped.arena.name == ("furnished" if "Furnished" in env_id else "room")
    if "Discrete" in env_id:
        assert env.action_space == gym.spaces.Discrete(5)
    else:
        assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert env.observation_space == gym.spaces.Box(0.0, 1.0, (16,), np.float32)
    # re-registering on import is idempotent and silent
    import importlib

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.reload(wallfollow)


@pytest.mark.parametrize("env_id", IDS)
def test_episode_is_truncated_at_250_never_terminated(env_id):
    env = gym.make(env_id)
    _, info = env.reset(seed=3)
    for t in range(250):
        obs, _z, terminated, truncated, info = env.step(info["reflex_action"])
        assert not terminated
        assert truncated == (t == 249)
        assert env.observation_space.contains(obs)
    # the running totals are the episode totals at the last step
    assert set(INFO_TYPES) | {"reflex_action"} <= set(info)
    for key, kind in INFO_TYPES.items():
        assert type(info[key]) is kind, key
    assert all(type(v) is float for v in info["pose"])
    assert env.action_space.contains(info["reflex_action"])


@pytest.mark.parametrize("env_id", IDS)
def test_monitor_logs_the_episode_totals(env_id):
    env = Monitor(gym.make(env_id), info_keywords=("failures", "collisions", "steer_total_deg"))
    _, info = env.reset(seed=0)
    total = 0.0
    steer = 0.0
    for _ in range(250):
        _, z, _, _truncated, info = env.step(info["reflex_action"])
        total += z
        steer += abs(info["steer_deg"])
    ep = info["episode"]
    assert ep["l"] == 250
    assert ep["r"] == pytest.approx(total, abs=1e-4)
    assert ep["steer_total_deg"] == pytest.approx(steer)
    assert ep["failures"] == info["failures"] and ep["collisions"] == 0


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_rollout_bit_for_bit(env_id):
    a = rollout(gym.make(env_id), seed=11)
    b = rollout(gym.make(env_id), seed=11)
    assert np.array_equal(a, b)
    c = rollout(gym.make(env_id), seed=12)
    assert not np.array_equal(a, c)


def test_reset_with_the_same_seed_replays_on_one_env():
    env = gym.make("WallFollowing-v1")
    a = rollout(env, seed=5)
    rollout(env, seed=6)
    assert np.array_equal(a, rollout(env, seed=5))


@pytest.mark.parametrize("env_id", IDS)
def test_pickle_round_trip_continues_identically(env_id):
    env = gym.make(env_id)
    _, info = env.reset(seed=2)
    for _ in range(30):
        _, _, _, _, info = env.step(info["reflex_action"])
    clone = pickle.loads(pickle.dumps(env))
    for key in ("pose", "grid", "grid_origin", "sector_distances", "tactile"):
        assert np.array_equal(getattr(clone.unwrapped, key), getattr(env.unwrapped, key)), key
    assert clone.unwrapped.reflex == env.unwrapped.reflex
    a = info["reflex_action"]
    for _ in range(40):
        o1, z1, _, _, i1 = env.step(a)
        o2, z2, _, _, i2 = clone.step(a)
        assert np.array_equal(o1, o2) and z1 == z2 and i1["pose"] == i2["pose"]
        a = i1["reflex_action"]


@pytest.mark.parametrize("sensing", ["grid", "ideal"])
def test_ideal_and_grid_sensing(sensing):
    env = gym.make("WallFollowing-v1", sensing=sensing)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    # ideal sensing is exact: dist_i = 1/d_i - 1 gives the perceived r equal to the true distance
    if sensing == "ideal":
        assert info["distance"] == pytest.approx(info["true_distance"], abs=1e-5)


BAD_BOX_ACTIONS = [
    (np.array([1.5], dtype=np.float32), "in \\[-1, 1\\]"),
    (np.array([-1.01]), "in \\[-1, 1\\]"),
    (np.array([np.nan], dtype=np.float32), "NaN"),
    (np.array([0.1, 0.2], dtype=np.float32), "shape \\(1,\\)"),
    (np.float32(0.3), "shape \\(1,\\)"),
    (np.zeros((1, 1), dtype=np.float32), "shape \\(1,\\)"),
    (np.array(["a"]), "numeric"),
    ([0.1, 0.2], "shape \\(1,\\)"),
]
BAD_DISCRETE_ACTIONS = [
    (5, "0..4"),
    (-1, "0..4"),
    (2.0, "integer"),
    (np.array([1]), "integer"),
    ("2", "integer"),
]


@pytest.mark.parametrize("action,message", BAD_BOX_ACTIONS)
def test_bad_box_actions_raise(action, message):
    env = WallFollowingEnv(sensing="ideal")
    env.reset(seed=0)
    pose = env.pose.copy()
    with pytest.raises(ValueError, match=message):
        env.step(action)
    assert np.array_equal(env.pose, pose)  # nothing happened


@pytest.mark.parametrize("action,message", BAD_DISCRETE_ACTIONS)
def test_bad_discrete_actions_raise(action, message):
    env = WallFollowingEnv(sensing="ideal", continuous=False)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)


@pytest.mark.parametrize("action", [np.int64(2), 2, np.array(3), np.uint8(0)])
def test_integer_like_discrete_actions_are_accepted(action):
    env = WallFollowingEnv(sensing="ideal", continuous=False)
    env.reset(seed=0)
    env.step(action)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"sensing": "lidar"}, "sensing"),
        ({"render_mode": "ascii"}, "render_mode"),
        ({"r_minus": 1.2}, "r_minus < r_plus"),
        ({"max_steer_deg": 0}, "max_steer_deg"),
        ({"follow_side": "up"}, "follow_side"),
        ({"speed": -1.0}, "speed"),
        ({"warmup_scans": -1}, "warmup_scans"),
        ({"grid_size": 32}, "size"),
        ({"arena": "kitchen"}, "unknown arena 'kitchen'"),
    ],
)
def test_bad_constructor_arguments_raise(kwargs, message):
    with pytest.raises(ValueError, match=message):
        WallFollowingEnv(**kwargs)


@pytest.mark.parametrize("env_id", ["WallFollowing-v1", "WallFollowingFurnishedDiscrete-v1"])
def test_rgb_array_render_and_draw(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    _, info = env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    path = np.array([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0]])
    drawn = env.unwrapped.draw(paths=[path], points=[(path, (255, 0, 0))])
    assert drawn.shape == frame.shape
    assert not np.array_equal(drawn, env.unwrapped.draw())  # the path shows
    # the robot is drawn where it is: its pixel is the robot colour
    from wallfollow.rendering import ROBOT

    x, y, h = info["pose"]  # a point of the body off the heading line
    col, row = env.unwrapped._renderer.to_px(
        x + 0.12 * np.cos(h + np.pi / 2), y + 0.12 * np.sin(h + np.pi / 2)
    )
    assert tuple(frame[row, col]) == ROBOT


def test_reflex_is_exposed_and_rebuildable():
    for env_id in IDS:
        reflex = gym.make(env_id).unwrapped.reflex
        assert isinstance(reflex, PaperReflex)
        assert type(reflex)(**reflex.get_params()) == reflex
        assert pickle.loads(pickle.dumps(reflex)) == reflex


def test_drawing_without_pygame_names_the_render_extra(monkeypatch):
    import sys

    env = WallFollowingEnv(sensing="ideal", render_mode="rgb_array")
    env.reset(seed=0)
    monkeypatch.setitem(sys.modules, "pygame", None)  # as if pygame were not installed
    with pytest.raises(ImportError, match="'render' extra"):
        env.render()


def test_import_does_not_load_pygame():
    import subprocess
    import sys

    code = "import sys, gymnasium as gym, wallfollow; gym.make('WallFollowing-v1').reset(seed=0); "
    code += "raise SystemExit(1 if 'pygame' in sys.modules else 0)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_reset_from_a_given_pose():
    env = gym.make("WallFollowing-v1")
    _, info = env.reset(seed=0, options={"pose": (1.0, 3.0, 1.5)})
    assert info["pose"] == (1.0, 3.0, 1.5)
    assert info["true_distance"] == pytest.approx(1.0)
    for bad, message in [
        ((0.1, 3.0, 0.0), "into a wall"),
        ((9.0, 3.0, 0.0), "into a wall"),
        ((1.0, 2.0), "pose"),
    ]:
        with pytest.raises(ValueError, match=message):
            env.reset(options={"pose": bad})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"start": 1})


def test_same_seed_same_rollout_in_another_process():
    import hashlib
    import subprocess
    import sys

    code = (
        "import hashlib, numpy as np, gymnasium as gym, wallfollow\n"
        "env = gym.make('WallFollowingFurnished-v1')\n"
        "obs, info = env.reset(seed=123)\n"
        "h = hashlib.sha256(obs.tobytes())\n"
        "for _ in range(300):\n"
        "    obs, z, te, tr, info = env.step(info['reflex_action'])\n"
        "    h.update(obs.tobytes()); h.update(np.array(info['pose'] + (z,)).tobytes())\n"
        "    if tr: obs, info = env.reset()\n"
        "print(h.hexdigest())\n"
    )
    env = gym.make("WallFollowingFurnished-v1")
    obs, info = env.reset(seed=123)
    h = hashlib.sha256(obs.tobytes())
    for _ in range(300):
        obs, z, _, truncated, info = env.step(info["reflex_action"])
        h.update(obs.tobytes())
        h.update(np.array((*info["pose"], z)).tobytes())
        if truncated:
            obs, info = env.reset()
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert other.stdout.strip() == h.hexdigest()
