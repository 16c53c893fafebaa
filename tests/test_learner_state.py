"""A TDLearner's whole state (sb3_cq.learners.state): get_state / set_state round trips, one robot or several
sharing the map, and check_state refusing every malformed entry by name before anything changes."""

import json
import re

import numpy as np
import pytest
from table1 import learner_kwargs

from sb3_cq.learners.state import PRUNE_EVERY, STATE_KEYS
from sb3_cq.learners.td import TDLearner
from sb3_cq.map.limits import InvalidMapStateError

STEER = [-30.0, -15.0, 0.0, 15.0, 30.0]
ACTIONS = [-1.0, -0.5, 0.0, 0.5, 1.0]


def reflex(x):
    return 4 if x[0] > 0.5 else 2


def make(action_mode="discrete", reward_mode="discounted", seed=0, **kwargs):
    return TDLearner(
        2, ACTIONS, action_mode, reward_mode, reflex_index=reflex, seed=seed, **learner_kwargs(**kwargs)
    )


def trained(n_robots=1, seed=0, steps=60, action_mode="continuous"):
    """A learner whose robots have each stepped through ``steps`` random situations (robot k from x + k)."""
    rng = np.random.default_rng(seed)
    learner = make(action_mode, "average", seed=seed, receptive_field=0.15)
    learner.set_n_robots(n_robots)
    for k in range(n_robots):
        learner.use_robot(k)
        learner.start(rng.random(2) + k)
    for _ in range(steps):
        for k in range(n_robots):
            learner.use_robot(k)
            learner.step(float(rng.choice([0.1, -3.0])), rng.random(2) + k, bool(rng.random() < 0.05))
    for k in range(n_robots):  # last, a situation inside a unit: a selected (blended) action, not a reflex's
        learner.use_robot(k)
        learner.step(0.1, learner.itpm.positions[k].copy())
    learner.use_robot(0)
    return learner


def assert_same_state(a, b):
    assert set(a) == set(b)
    for key, value in a.items():
        if isinstance(value, np.ndarray):
            assert b[key].dtype == value.dtype, key
            np.testing.assert_array_equal(b[key], value, err_msg=key)
        else:
            assert type(b[key]) is type(value) and b[key] == value, key


def test_state_round_trip_continues_identically():
    rng = np.random.default_rng(5)
    xs, zs = rng.random((400, 2)), rng.choice([0.1, -3.0], size=400)
    a = make("discrete", "average", exploration_rate=0.2, receptive_field=0.15)
    a.start(xs[0])
    for t in range(1, 200):
        a.step(zs[t], xs[t])
    b = make("discrete", "average", exploration_rate=0.2, receptive_field=0.15)
    b.set_state(a.get_state())
    da = [a.step(zs[t], xs[t]) for t in range(200, 400)]
    db = [b.step(zs[t], xs[t]) for t in range(200, 400)]
    assert da == db
    np.testing.assert_array_equal(a.itpm.q_values, b.itpm.q_values)
    assert a.itpm.edges == b.itpm.edges and (a.rho, a.beta) == (b.rho, b.beta)


def test_one_robot_state_round_trip_is_exact():
    a = trained()
    state = a.get_state()
    assert set(state) == STATE_KEYS  # one robot: no n_robots, no robot<k>_* entries
    assert state["right"] + state["left"] > 0.0  # a blend is part of the state
    b = make("continuous", "average", seed=1, receptive_field=0.15)
    b.set_state(state)
    assert_same_state(b.get_state(), state)
    assert b.action_value == a.action_value and b.pair == a.pair and b.robot.active == a.robot.active


def test_several_robots_state_round_trip_is_exact_and_each_robot_continues_identically():
    a = trained(n_robots=3)
    state = a.get_state()
    assert state["n_robots"] == 3
    assert {key for key in state if key.startswith("robot")} == {
        f"robot{k}_{part}" for k in (1, 2) for part in ("traces", "active", "pair", "weights")
    }
    b = make("continuous", "average", seed=1, receptive_field=0.15)  # one robot until set_state
    b.set_state(state)
    assert b.n_robots == 3
    assert_same_state(b.get_state(), state)
    for k in range(3):
        a.use_robot(k)
        b.use_robot(k)
        assert (b.pair, b.greedy, b.action_value) == (a.pair, a.greedy, a.action_value)
        np.testing.assert_array_equal(b.itpm.traces, a.itpm.traces)  # robot k's own traces
    rng = np.random.default_rng(9)
    for _ in range(30):
        for k in range(3):
            z, x = float(rng.choice([0.1, -3.0])), rng.random(2) + k
            a.use_robot(k)
            b.use_robot(k)
            assert a.step(z, x) == b.step(z, x)
    assert_same_state(b.get_state(), a.get_state())


def test_check_state_returns_the_checked_entries_and_changes_nothing():
    a = trained(n_robots=2)
    state = a.get_state()
    rng, active, checked = a.check_state(state)
    assert rng.bit_generator.state == a.rng.bit_generator.state and rng is not a.rng
    assert active == state["active"].tolist()
    assert checked == {key: state[key] for key in checked}
    assert set(checked) == {"rho", "beta", "unit", "action_index", "right", "left", "since_prune"}
    assert_same_state(a.get_state(), state)


def _bad_entries():
    """(the entries to change, the entry the error must name) on a 2-robot continuous state with n units."""
    huge = 10**6  # beyond any unit index of these maps
    return [
        ({"rho": np.nan}, "rho"),
        ({"rho": float("inf")}, "rho"),
        ({"rho": "0.1"}, "rho"),
        ({"rho": True}, "rho"),
        ({"beta": 0.0}, "beta"),  # β in (0, 1]
        ({"beta": 1.5}, "beta"),
        ({"unit": huge}, "unit"),
        ({"unit": -2}, "unit"),
        ({"unit": 0.0}, "unit"),
        ({"unit": True}, "unit"),
        ({"action_index": 5}, "action_index"),  # M = 5
        ({"action_index": -1}, "action_index"),
        ({"right": 0.6}, "right"),  # κ / (2 + d²) <= 1/2
        ({"left": -0.1}, "left"),
        ({"greedy": 1}, "greedy"),
        ({"max_units_warned": "no"}, "max_units_warned"),
        ({"since_prune": -1}, "since_prune"),
        ({"active": [0]}, "active"),
        ({"active": np.array([0.0])}, "active"),
        ({"active": np.array([[0]])}, "active"),
        ({"active": np.array([0, 0])}, "active"),
        ({"active": np.array([huge])}, "active"),
        ({"rng_state": "not json"}, "rng_state"),
        ({"rng_state": 5}, "rng_state"),
        ({"rng_state": json.dumps({"bit_generator": "Evil", "state": {}})}, "rng_state"),
        ({"rng_state": " " * (2**16 + 1)}, "rng_state"),
        ({"n_robots": 0}, "n_robots"),
        ({"n_robots": 10**6}, "n_robots"),
        ({"n_robots": True}, "n_robots"),
        ({"n_robots": 2.0}, "n_robots"),
        ({"robot1_traces": np.zeros((1, 5))}, "robot1_traces"),
        ({"robot1_traces": "traces"}, "robot1_traces"),
        ({"robot1_active": np.array([0, 0])}, "robot1_active"),
        ({"robot1_active": np.array([-1])}, "robot1_active"),
        ({"robot1_pair": np.array([huge, 0, 0, 1])}, "robot1_pair"),
        ({"robot1_pair": np.array([0, 5, 0, 1])}, "robot1_pair"),
        ({"robot1_pair": np.array([0, 2, PRUNE_EVERY + 1, 1])}, "robot1_pair"),
        ({"robot1_pair": np.array([0, 2, 0, 2])}, "robot1_pair"),
        ({"robot1_pair": np.array([0, 2, 0])}, "robot1_pair"),
        ({"robot1_weights": np.array([0.6, 0.0])}, "robot1_weights"),
        ({"robot1_pair": np.array([0, 0, 0, 1]), "robot1_weights": np.array([0.0, 0.1])}, "robot1_weights"),
        ({"robot1_pair": np.array([0, 4, 0, 1]), "robot1_weights": np.array([0.1, 0.0])}, "robot1_weights"),
        ({"q_values": "q"}, "q_values"),  # the map's entries: ITPM.check_state (tests/test_itpm.py)
    ]


@pytest.mark.parametrize(("changes", "entry"), _bad_entries())
def test_a_malformed_entry_is_refused_by_name_and_nothing_changes(changes, entry):
    state = trained(n_robots=2).get_state()
    state.update(changes)
    target = trained(seed=1)  # another learner, one robot: a partial restore would show
    before = target.get_state()
    match = re.escape(f"entry '{entry}'")
    with pytest.raises(InvalidMapStateError, match=match):
        target.check_state(state)
    with pytest.raises(InvalidMapStateError, match=match):
        target.set_state(state)
    assert target.n_robots == 1
    assert_same_state(target.get_state(), before)


@pytest.mark.parametrize("traces", [np.nan, 2.0, -0.5])
def test_another_robots_traces_must_be_replacing_traces(traces):
    state = trained(n_robots=2).get_state()
    state["robot1_traces"] = np.full_like(state["robot1_traces"], traces)
    with pytest.raises(InvalidMapStateError, match=re.escape("entry 'robot1_traces'")):
        make().set_state(state)


@pytest.mark.parametrize(("best", "right", "left"), [(4, 0.1, 0.0), (0, 0.0, 0.1)])
def test_a_blend_weight_toward_a_missing_neighbour_is_refused(best, right, left):
    # l = M−1 has no a_{l+1}, l = 0 no a_{l−1}: their weights are 0 (section 3.2 at the ends of the range)
    state = trained().get_state()
    state.update(action_index=best, right=right, left=left)
    target = trained(seed=1)
    before = target.get_state()
    with pytest.raises(InvalidMapStateError, match=re.escape("entries 'right'/'left'")):
        target.set_state(state)
    assert_same_state(target.get_state(), before)
    state.update(right=0.0, left=0.0)  # the same pair without the weights is fine
    target.set_state(state)
    assert target.pair.best == best


def test_missing_and_unknown_entries_are_named():
    state = trained().get_state()
    del state["rho"]
    with pytest.raises(InvalidMapStateError, match=re.escape("missing ['rho'], unknown []")):
        make().set_state(state)
    state = trained().get_state()
    state["bogus"] = 1
    with pytest.raises(InvalidMapStateError, match=re.escape("missing [], unknown ['bogus']")):
        make().set_state(state)
    state = trained(n_robots=2).get_state()
    state["n_robots"] = 3  # robot 2's entries are then missing
    missing = sorted(f"robot2_{part}" for part in ("traces", "active", "pair", "weights"))
    with pytest.raises(InvalidMapStateError, match=re.escape(f"missing {missing}, unknown []")):
        make().set_state(state)
    state = trained(n_robots=2).get_state()
    del state["n_robots"]  # one robot: robot 1's entries are then unknown
    unknown = sorted(f"robot1_{part}" for part in ("traces", "active", "pair", "weights"))
    with pytest.raises(InvalidMapStateError, match=re.escape(f"missing [], unknown {unknown}")):
        make().set_state(state)
    with pytest.raises(InvalidMapStateError, match="expected a dict of state entries, got list"):
        make().set_state([])


def test_bad_robot_state_in_a_file_is_refused():
    learner = TDLearner(2, STEER, reflex_index=lambda x: 2, seed=0, **learner_kwargs())
    learner.set_n_robots(2)
    learner.start(np.zeros(2))
    state = learner.get_state()
    state["robot1_pair"] = np.array([5, 0, 0, 1])
    with pytest.raises(ValueError, match="robot 1's current pair"):
        TDLearner(2, STEER, reflex_index=lambda x: 2, **learner_kwargs()).set_state(state)
    state = learner.get_state()
    state["n_robots"] = 10**6
    with pytest.raises(ValueError, match="robots"):
        TDLearner(2, STEER, reflex_index=lambda x: 2, **learner_kwargs()).set_state(state)
