"""Experience replay (``replay_size`` K, ``replay_updates`` n; sb3_cq.learners.replay, Lin 1992):
hand-computed replay updates on a two-unit map, what a replay leaves alone, the bounded ring buffer, the
default's bit identity, the checks of bad arguments and bad saved buffers, and save -> load -> continue."""

from __future__ import annotations

import numpy as np
import pytest
from table1 import learner_kwargs
from test_learner_state import assert_same_state

from sb3_cq import ContinuousActionQ
from sb3_cq.learners.replay import MAX_REPLAY_SIZE, MAX_REPLAY_UPDATES, ReplayBuffer, replay_kernel
from sb3_cq.learners.state import STATE_KEYS
from sb3_cq.learners.td import TDLearner
from sb3_cq.map.itpm import ITPM
from sb3_cq.map.kernels import TDRule
from sb3_cq.map.limits import InvalidMapStateError

ACTIONS = np.array([-1.0, 0.0, 1.0])


def two_unit_map() -> ITPM:
    """Units 0 at x = 0 with Q = [1, 2, 0.5] and 1 at x = 1 with Q = [0.3, 0.9, 0.6]; traces 0.7 on unit 0."""
    itpm = ITPM(1, 3, receptive_field=0.2, nearest_lr=0.05, neighbor_lr=0.005)
    itpm.add_unit(np.array([0.0]), np.array([1.0, 2.0, 0.5]), np.array([0.7, 0.0, 0.0]))
    itpm.add_unit(np.array([1.0]), np.array([0.3, 0.9, 0.6]), np.zeros(3))
    itpm.add_edge(0, 1)
    return itpm


def replay(itpm, buffer, *, average=False, continuous=False, rho=0.0, alpha=0.1) -> int:
    td = tuple(TDRule(0.7 * 0.95, 0.95, average, continuous, ACTIONS, 1.0, 0.0))
    picks = np.arange(buffer.size, dtype=np.int64)
    return replay_kernel(tuple(itpm.arrays), td, 0.2, buffer.floats, buffer.ints, picks, alpha, rho)


def buffer_of(*transitions) -> ReplayBuffer:
    """A buffer of (x, l, (right, left), z, x' or None) transitions, each from its own x."""
    buffer = ReplayBuffer(8, 1)
    for x, best, weights, reward, x_next in transitions:
        buffer.begin(np.array([x]))
        buffer.record(best, weights, reward, None if x_next is None else np.array([x_next]))
    return buffer


def test_a_discounted_discrete_replay_by_hand():
    itpm = two_unit_map()
    # x = 0.05 (unit 0), a_0, z = 0.5, x' = 0.98 (unit 1): target 0.5 + 0.95 max(0.3, 0.9, 0.6) = 1.355,
    # δ = 1.355 − Q(0, 0) = 0.355, ΔQ(0, 0) = 0.1 × 0.355
    assert replay(itpm, buffer_of((0.05, 0, (0.0, 0.0), 0.5, 0.98))) == 1
    np.testing.assert_allclose(itpm.q_values, [[1.0355, 2.0, 0.5], [0.3, 0.9, 0.6]], rtol=0, atol=1e-15)


def test_an_average_reward_blended_replay_by_hand():
    itpm = two_unit_map()
    # the stored action: l = 1 with right 0.25, left 0.2 (N = 1.45), so
    # Q(0, a) = (2 + 0.25 × 0.5 + 0.2 × 1) / 1.45;
    # at unit 1 the greedy blend: l = 1, right = 1 / (2 + 0.3²), left = 1 / (2 + 0.6²)
    right, left = 1 / 2.09, 1 / 2.36
    q_next = (0.9 + right * 0.6 + left * 0.3) / (1 + right + left)
    delta = 0.5 - 0.2 + q_next - 2.325 / 1.45  # R-learning: z − ρ + Q(b', a*) − Q(b, a), ρ = 0.2
    step = 0.1 * delta / 1.45
    assert replay(itpm, buffer_of((0.05, 1, (0.25, 0.2), 0.5, 0.98)), average=True, continuous=True, rho=0.2)
    assert itpm.q_values[0].tolist() == pytest.approx(
        [1 + 0.2 * step, 2 + step, 0.5 + 0.25 * step], abs=1e-15
    )
    assert itpm.q_values[1].tolist() == [0.3, 0.9, 0.6]


def test_a_terminal_replay_targets_z_alone_and_one_outside_every_field_is_skipped():
    itpm = two_unit_map()
    # terminal: target z = −1, δ = −1 − Q(1, 2) = −1.6; then x = 0.5 lies outside both fields: skipped
    assert replay(itpm, buffer_of((0.97, 2, (0.0, 0.0), -1.0, None), (0.5, 0, (0.0, 0.0), 9.0, 0.0))) == 1
    np.testing.assert_allclose(itpm.q_values, [[1.0, 2.0, 0.5], [0.3, 0.9, 0.6 - 0.16]], rtol=0, atol=1e-15)


def test_a_replay_moves_no_unit_and_touches_no_edge_nor_trace():
    itpm = two_unit_map()
    before = itpm.get_state()
    replay(itpm, buffer_of((0.05, 0, (0.0, 0.0), 0.5, 0.98), (0.99, 1, (0.0, 0.0), 0.1, 0.02)))
    after = itpm.get_state()
    assert not np.array_equal(after["q_values"], before["q_values"])  # it did learn
    for key in ("positions", "traces", "edges"):
        np.testing.assert_array_equal(after[key], before[key], err_msg=key)


def test_the_ring_buffer_keeps_the_last_k_transitions():
    buffer = ReplayBuffer(3, 1)
    buffer.begin(np.array([0.0]))
    for t in range(7):  # transition t: z = t, from x = t to x' = t + 1, at row t mod 3
        buffer.record(1, (0.0, 0.0), float(t), np.array([t + 1.0]))
    assert (buffer.size, buffer.head) == (3, 1)
    assert buffer.floats[:, 4].tolist() == [6.0, 4.0, 5.0]  # z
    assert buffer.floats[:, 0].tolist() == [6.0, 4.0, 5.0] and buffer.floats[:, 1].tolist() == [7.0, 5.0, 6.0]
    buffer.record(0, (0.0, 0.0), 7.0, None)  # a terminal state ends the chain: nothing is recorded after it
    buffer.record(0, (0.0, 0.0), 8.0, np.array([0.0]))
    assert buffer.floats[:, 4].tolist() == [6.0, 7.0, 5.0] and buffer.ints[1].tolist() == [0, 1]


def make(seed=0, **kwargs) -> TDLearner:
    return TDLearner(
        2, [-1.0, -0.5, 0.0, 0.5, 1.0], "continuous", "average", reflex_index=lambda x: 2, seed=seed,
        **learner_kwargs(receptive_field=0.15, **kwargs),
    )  # fmt: skip


def run(learner: TDLearner, xs: np.ndarray, zs: np.ndarray) -> None:
    """Two robots stepping in turn through ``xs`` (robot k at x + k), every 50th step a failure."""
    learner.set_n_robots(2)
    for k in range(2):
        learner.use_robot(k)
        if learner.unit < 0:
            learner.start(xs[0] + k)
    for t, (x, z) in enumerate(zip(xs, zs, strict=True)):
        for k in range(2):
            learner.use_robot(k)
            learner.step(float(z), x + k, failure=t % 50 == 49)
    learner.use_robot(0)


def test_replay_off_is_the_paper_learner_and_its_state_has_no_replay_entries():
    rng = np.random.default_rng(3)
    xs, zs = rng.random((300, 2)), rng.choice([0.1, -3.0], size=300)
    paper, off, on = make(), make(replay_size=0, replay_updates=0), make(replay_size=50, replay_updates=2)
    for learner in (paper, off, on):
        run(learner, xs, zs)
    assert_same_state(off.get_state(), paper.get_state())
    assert set(paper.get_state()) - STATE_KEYS == {"n_robots"} | {
        f"robot1_{part}" for part in ("traces", "active", "pair", "weights")
    }
    assert not np.array_equal(on.itpm.q_values[:20], paper.itpm.q_values[:20])


def test_replays_leave_rho_and_beta_to_the_real_steps():
    # one step from the same start: ρ and β after it are those of the step, whatever is replayed
    learners = [make(), make(replay_size=10, replay_updates=16)]
    for learner in learners:
        learner.start(np.array([0.5, 0.5]))
        learner.step(-3.0, np.array([0.52, 0.5]))
    assert learners[0].rho == learners[1].rho != 0.0 and learners[0].beta == learners[1].beta


def test_save_load_continue_is_learning_on_and_the_order_is_the_seeds():
    rng = np.random.default_rng(4)
    xs, zs = rng.random((400, 2)), rng.choice([0.1, -3.0], size=400)
    a, twin = make(seed=1, replay_size=64, replay_updates=4), make(seed=1, replay_size=64, replay_updates=4)
    run(a, xs[:200], zs[:200])
    run(twin, xs[:200], zs[:200])
    assert_same_state(twin.get_state(), a.get_state())  # deterministic given the seed, with two robots
    state = a.get_state()
    assert state["replay_cursor"].tolist() == [200 % 64, 64, 1] and state["robot1_replay_floats"].shape == (
        64,
        7,
    )
    b = make(seed=1, replay_size=64, replay_updates=4)
    b.set_state(state)
    run(a, xs[200:], zs[200:])
    run(b, xs[200:], zs[200:])
    assert_same_state(b.get_state(), a.get_state())


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda s: s.pop("robot1_replay_last"), "missing"),
        (lambda s: s.update(replay_cursor=np.array([5, 100, 1])), "head 5 does not follow"),
        (lambda s: s.update(replay_cursor=np.array([0, 101, 1])), "size in"),
        (lambda s: s["replay_ints"].__setitem__((0, 0), 5), r"actions in \[0, 5\)"),
        (lambda s: s["replay_floats"].__setitem__((0, 0), np.nan), "finite numbers"),
        (lambda s: s.update(replay_floats=s["replay_floats"][:, :6]), "7 columns"),
    ],
)
def test_a_damaged_saved_buffer_is_refused_by_name(change, words):
    a = make(replay_size=256, replay_updates=1)  # 100 transitions: not full, the head is at row 100
    run(a, np.random.default_rng(0).random((100, 2)), np.full(100, 0.1))
    state = a.get_state()
    change(state)
    b = make(replay_size=256, replay_updates=1)
    before = b.get_state()
    with pytest.raises(InvalidMapStateError, match=words):
        b.set_state(state)
    assert_same_state(b.get_state(), before)
    with pytest.raises(InvalidMapStateError, match="unknown"):  # a buffer where the learner keeps none
        make().set_state(a.get_state())


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"replay_size": -1, "replay_updates": 1}, r"replay_size must be an integer in \[0, "),
        ({"replay_size": 1.5, "replay_updates": 1}, "replay_size must be an integer"),
        ({"replay_size": True, "replay_updates": 1}, "replay_size must be an integer"),
        ({"replay_size": MAX_REPLAY_SIZE + 1, "replay_updates": 1}, "replay_size must be an integer"),
        ({"replay_size": 10, "replay_updates": MAX_REPLAY_UPDATES + 1}, "replay_updates must be an integer"),
        ({"replay_size": 10}, "must both be 0"),
        ({"replay_updates": 4}, "must both be 0"),
    ],
)
def test_bad_replay_arguments_are_refused(kwargs, words):
    with pytest.raises(ValueError, match=words):
        ContinuousActionQ("ITPMPolicy", "MountainCarContinuous-v0", **kwargs)


def test_a_model_file_keeps_the_buffers(tmp_path):
    from stable_baselines3.common.env_util import make_vec_env

    env = make_vec_env("MountainCarContinuous-v0", n_envs=2, seed=0)
    model = ContinuousActionQ(
        "ITPMPolicy", env, seed=0, observation_scale="bounds", replay_size=100, replay_updates=3
    ).learn(300)
    model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip")
    assert (loaded.replay_size, loaded.replay_updates) == (100, 3)
    assert_same_state(loaded.policy.learner.get_state(), model.policy.learner.get_state())
    assert loaded.policy.learner.robots[1].replay.size == 100
