"""Property-based tests of the map under the learner (hypothesis): invariants after any sequence of steps.

After any sequence of observations, rewards, failure flags and episode ends fed to ``TDLearner``:
edges are symmetric with no self-loops, every position and Q-value is finite, every trace lies in
[0, 1], a unit is added only by the insertion rules of section 2.3 (an empty map, x' outside the
nearest unit's receptive field, or a failure state) and then sits at x', and the unit count never
exceeds ``max_units``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from table1 import learner_kwargs

from sb3_cq.learners.td import TDLearner
from sb3_cq.map.itpm import ITPM

OBS_DIM = 3
N_ACTIONS = 5
ACTIONS = np.linspace(-30.0, 30.0, N_ACTIONS).tolist()  # [deg]
VARIANTS = [(a, r) for a in ("continuous", "discrete") for r in ("discounted", "average")]

# coordinates from a small grid so that sequences revisit receptive fields as well as leave them
coordinate = st.sampled_from([0.0, 0.05, 0.1, 0.15, 0.3, 0.6, 1.0])
observation = st.lists(coordinate, min_size=OBS_DIM, max_size=OBS_DIM).map(np.array)
transition = st.tuples(
    observation,
    st.floats(-3.0, 3.0, allow_nan=False),  # z
    st.booleans(),  # failure
    st.integers(0, 9).map(lambda k: k == 0),  # the episode ends after this step (1 in 10)
)
sequence = st.lists(transition, min_size=1, max_size=60)


def reflex_index(obs: np.ndarray) -> int:
    """A deterministic stand-in for the env's reflex: any pure function of the observation."""
    return int(obs.sum() * 7) % N_ACTIONS


def check_map(itpm: ITPM, max_units: int | None) -> None:
    n = itpm.n_units
    assert max_units is None or n <= max_units
    assert itpm.positions.shape == (n, OBS_DIM)
    assert itpm.q_values.shape == itpm.traces.shape == (n, N_ACTIONS)
    assert np.isfinite(itpm.positions).all()
    assert np.isfinite(itpm.q_values).all()
    assert ((itpm.traces >= 0.0) & (itpm.traces <= 1.0)).all()
    edges = itpm.edges
    assert len(edges) == itpm.n_edges
    for i, j in edges:
        assert 0 <= i < j < n, f"edge {(i, j)} is a self-loop or names a missing unit"
    for i in range(n):
        for j in itpm.neighbors(i):
            assert i != j, f"self-loop at unit {i}"
            assert i in itpm.neighbors(j), f"edge {i}-{j} is not symmetric"
            assert (min(i, j), max(i, j)) in edges


def expect_insertion(itpm: ITPM, x: np.ndarray, failure: bool) -> bool:
    """Section 2.3, step 2: insert when the map is empty, x' is outside the nearest field, or a failure."""
    if itpm.is_full:
        return False
    b, dist = itpm.nearest(x)
    return b < 0 or dist > itpm.receptive_field or failure


def run(learner: TDLearner, steps, max_units: int | None) -> None:
    itpm = learner.itpm
    started = False
    for x, z, failure, episode_end in steps:
        n_before = itpm.n_units
        if not started:
            expected = expect_insertion(itpm, x, False)
            learner.start(x)
            started = True
        else:
            expected = expect_insertion(itpm, x, failure)
            delta = learner.step(z, x, failure=failure)
            assert np.isfinite(delta)
        added = itpm.n_units - n_before
        assert added == int(expected), f"{added} units added, the insertion rules ask for {int(expected)}"
        if added:
            np.testing.assert_allclose(itpm.positions[-1], x, atol=1e-12)  # w_u = x' (2.1); Δw = δ·0
        check_map(itpm, max_units)
        if episode_end:
            learner.end_episode()
            assert not learner.itpm.traces.any(), "traces survive the end of an episode"
            started = False


@pytest.mark.parametrize(("action_mode", "reward_mode"), VARIANTS)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    steps=sequence,
    receptive_field=st.sampled_from([0.05, 0.2, 0.5]),
    max_units=st.one_of(st.none(), st.integers(1, 8)),
    learning_rate=st.sampled_from([0.1, 1.0]),
    exploration_rate=st.sampled_from([0.0, 0.3]),
    unbiased=st.booleans(),
    seed=st.integers(0, 2**16),
)
def test_map_invariants_hold_after_any_sequence(
    action_mode,
    reward_mode,
    steps,
    receptive_field,
    max_units,
    learning_rate,
    exploration_rate,
    unbiased,
    seed,
):
    learner = TDLearner(
        OBS_DIM,
        ACTIONS,
        action_mode=action_mode,
        reward_mode=reward_mode,
        reflex_index=None if unbiased else reflex_index,
        max_units=max_units,
        seed=seed,
        **learner_kwargs(receptive_field=receptive_field, exploration_rate=exploration_rate),
    )
    learner.learning_rate = learning_rate
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the once-only max_units warning
        run(learner, steps, max_units)


@pytest.mark.parametrize(("action_mode", "reward_mode"), VARIANTS)
@settings(max_examples=15, deadline=None)
@given(steps=sequence, seed=st.integers(0, 2**16))
def test_state_round_trip_continues_identically(action_mode, reward_mode, steps, seed):
    """get_state/set_state mid-sequence, then the same steps: the same map, bit for bit."""
    kwargs = dict(
        action_mode=action_mode,
        reward_mode=reward_mode,
        reflex_index=reflex_index,
        seed=seed,
        **learner_kwargs(),
    )
    straight = TDLearner(OBS_DIM, ACTIONS, **kwargs)
    half = len(steps) // 2
    run(straight, steps[:half], None)
    resumed = TDLearner(OBS_DIM, ACTIONS, **kwargs)
    resumed.set_state(straight.get_state())
    for learner in (straight, resumed):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            _continue(learner, steps[half:])
    a, b = straight.get_state(), resumed.get_state()
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(np.asarray(a[key]), np.asarray(b[key]), err_msg=key)


def _continue(learner: TDLearner, steps) -> None:
    for x, z, failure, episode_end in steps:
        if learner.unit < 0:
            learner.start(x)
        else:
            learner.step(z, x, failure=failure)
        if episode_end:
            learner.end_episode()
