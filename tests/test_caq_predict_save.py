"""SB3 contract of ContinuousActionQ: predict() shapes and purity, the reflex outside every receptive field,
save()/load() round trips after growth, and evaluate_policy()."""

import numpy as np
import pytest
from corridor import STEPS, make_corridor
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from sb3_cq import ContinuousActionQ

VARIANTS = [
    ("continuous", "discounted", False),
    ("continuous", "average", False),
    ("discrete", "discounted", True),
    ("discrete", "average", True),
]
IDS = [f"{a}-{r}" for a, r, _ in VARIANTS]


def trained(action_mode, reward_mode, discrete_env, steps=300, **kwargs):
    env = make_corridor(discrete=discrete_env)
    model = ContinuousActionQ(
        "ITPMPolicy", env, action_mode=action_mode, reward_mode=reward_mode, seed=0, **kwargs
    )
    return model.learn(steps)


def snapshot(model):
    state = model.policy.learner.get_state()
    return {k: np.asarray(v).copy() for k, v in state.items()}


def assert_same_state(a, b):
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_predict_shapes_single_and_batched(action_mode, reward_mode, discrete_env):
    model = trained(action_mode, reward_mode, discrete_env, steps=100)
    obs = model.env.reset()
    one, state = model.predict(obs[0], deterministic=True)
    batch, _ = model.predict(np.repeat(obs, 3, axis=0), deterministic=True)
    single_batch, _ = model.predict(obs, deterministic=True)
    if discrete_env:
        assert one.shape == () and batch.shape == (3,) and single_batch.shape == (1,)
        assert np.issubdtype(batch.dtype, np.integer)
    else:
        assert one.shape == (1,) and batch.shape == (3, 1) and single_batch.shape == (1, 1)
        assert batch.dtype == np.float32 and np.all(np.abs(batch) <= 1.0)
    assert state is None
    assert model.action_space.contains(one)
    np.testing.assert_array_equal(batch[0], one)


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_predict_never_changes_the_model(action_mode, reward_mode, discrete_env):
    model = trained(action_mode, reward_mode, discrete_env, exploration_rate=0.3 if discrete_env else 0.0)
    before = snapshot(model)
    rng = np.random.default_rng(0)
    for deterministic in (True, False):
        model.predict(rng.random((50, 16)).astype(np.float32), deterministic=deterministic)
    assert_same_state(before, snapshot(model))


def test_predict_uses_the_reflex_outside_every_receptive_field():
    model = trained("continuous", "discounted", False)
    itpm = model.policy.itpm
    far = np.zeros((1, 16), dtype=np.float32)  # nothing seen: every bump is 0
    assert itpm.nearest(far[0])[1] > itpm.receptive_field
    action, _ = model.predict(far, deterministic=True)
    reflex = model.reflex(far[0])
    assert action[0, 0] == pytest.approx(STEPS[np.argmin(np.abs(STEPS - reflex[0]))])
    fresh = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=0)  # empty map: the reflex acts everywhere
    obs = fresh.env.reset()
    a, _ = fresh.predict(obs, deterministic=True)
    assert a[0, 0] == pytest.approx(STEPS[np.argmin(np.abs(STEPS - fresh.reflex(obs[0])[0]))])


def test_predict_inside_a_receptive_field_uses_the_nearest_unit_blend():
    model = trained("continuous", "discounted", False)
    learner = model.policy.learner
    x = model.policy.itpm.positions[3].astype(np.float32)
    action, _ = model.predict(x, deterministic=True)
    values, _, inside = learner.greedy_actions(x[None].astype(np.float64))
    assert inside[0] and action[0] == pytest.approx(values[0], abs=1e-6)


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_save_load_exact_round_trip_after_growth(tmp_path, action_mode, reward_mode, discrete_env):
    model = trained(action_mode, reward_mode, discrete_env, steps=400, receptive_field=0.01)
    assert model.policy.itpm.n_units > 64  # the arrays have grown past their first capacity
    obs = np.random.default_rng(1).random((20, 16)).astype(np.float32)
    expected, _ = model.predict(obs, deterministic=True)
    model.save(tmp_path / "caq")
    for env in (None, make_corridor(discrete=discrete_env)):
        loaded = ContinuousActionQ.load(tmp_path / "caq", env=env)
        assert_same_state(snapshot(model), snapshot(loaded))
        assert loaded.policy.itpm.edges == model.policy.itpm.edges
        got, _ = loaded.predict(obs, deterministic=True)
        np.testing.assert_array_equal(got, expected)
        assert (loaded.action_mode, loaded.reward_mode, loaded.n_actions) == (action_mode, reward_mode, 5)
    n_units = loaded.policy.itpm.n_units
    loaded.learn(300)  # learning continues after load()
    assert loaded.policy.itpm.n_units >= n_units and loaded.num_timesteps == 300


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_train_save_load_train_equals_straight_training(tmp_path, action_mode, reward_mode, discrete_env):
    kwargs = {"exploration_rate": 0.2} if action_mode == "discrete" else {}
    straight = trained(action_mode, reward_mode, discrete_env, steps=130, **kwargs)
    straight.learn(130, reset_num_timesteps=False)
    first = trained(action_mode, reward_mode, discrete_env, steps=130, **kwargs)
    first.save(tmp_path / "half")
    resumed = ContinuousActionQ.load(tmp_path / "half", env=first.get_env(), force_reset=False)
    resumed.learn(130, reset_num_timesteps=False)
    assert_same_state(snapshot(straight), snapshot(resumed))


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_evaluate_policy(action_mode, reward_mode, discrete_env):
    model = trained(action_mode, reward_mode, discrete_env, steps=200)
    before = snapshot(model)
    mean, std = evaluate_policy(model, Monitor(make_corridor(discrete=discrete_env)), n_eval_episodes=3)
    assert np.isfinite(mean) and np.isfinite(std) and -150.0 <= mean <= 5.0
    assert_same_state(before, snapshot(model))
