"""Hand-computed cases for the learner of sections 2.3 and 3 (see sb3_cq/learners/td.py for the readings); the
selection formulas of 3.1 and 3.2 alone: tests/test_selection.py."""

import warnings

import numpy as np
import pytest
from table1 import learner_kwargs

from sb3_cq.learners.selection import blended_q, continuous_selection
from sb3_cq.learners.td import NonFiniteObservationError, TDLearner

LG = 0.7 * 0.95  # λγ


# ------------------------------------------------------- the learner, by hand
def reflex(x):
    return 4 if x[0] > 0.5 else 2


def make(action_mode="discrete", reward_mode="discounted", **kwargs):
    return TDLearner(
        2,
        [-1.0, -0.5, 0.0, 0.5, 1.0],
        action_mode,
        reward_mode,
        reflex_index=reflex,
        seed=0,
        **learner_kwargs(**kwargs),
    )


def test_new_unit_is_initialised_from_the_reflex():
    lrn = make()
    lrn.start(np.array([0.9, 0.0]))
    q = lrn.itpm.q_values[0]
    assert q[4] == 3.0  # Q(u, a') = k_q
    assert np.all((q[:4] >= 0.0) & (q[:4] <= 1.5))  # the others uniform in [0, k_q/2]
    np.testing.assert_array_equal(lrn.itpm.traces[0], [0, 0, 0, 0, 1])  # e(u, a') = 1, others 0
    assert lrn.pair.best == 4 and lrn.action_value == 1.0 and lrn.unit == 0


def test_discrete_discounted_sarsa_lambda_three_steps_by_hand():
    lrn = make()
    lrn.start(np.array([0.0, 0.0]))
    lrn.itpm.q_values[0] = [0.5, 1.0, 3.0, 0.2, 0.1]
    # step 1: inside the receptive field of unit 0; δ = z + γ Q(i', a') − Q(i, a)
    delta = lrn.step(0.1, np.array([0.05, 0.0]))
    assert delta == pytest.approx(0.1 + 0.95 * 3.0 - 3.0)
    assert lrn.itpm.q_values[0, 2] == pytest.approx(3.0 + 0.1 * delta)
    np.testing.assert_allclose(lrn.itpm.positions[0], [0.05 * 0.05, 0.0])  # Δw_b' = δ (x' − w_b')
    assert lrn.itpm.n_units == 1 and lrn.itpm.n_edges == 0
    q02 = lrn.itpm.q_values[0, 2]
    # step 2: outside every receptive field → unit 1 from the reflex (a' = 4); it shares δ via e(u, a') = 1
    delta2 = lrn.step(-3.0, np.array([1.0, 1.0]))
    assert delta2 == pytest.approx(-3.0 + 0.95 * 3.0 - q02)
    assert lrn.itpm.n_units == 2 and lrn.itpm.edges == {(0, 1)}
    assert lrn.itpm.q_values[0, 2] == pytest.approx(q02 + 0.1 * delta2)
    assert lrn.itpm.q_values[1, 4] == pytest.approx(3.0 + 0.1 * delta2)
    w0 = np.array([0.0025, 0.0])
    np.testing.assert_allclose(lrn.itpm.positions[0], w0 + 0.005 * (np.array([1.0, 1.0]) - w0))  # δ_r
    assert (lrn.unit, lrn.pair.best) == (1, 4)
    q_before = lrn.itpm.q_values.copy()
    # step 3: a failure state inside unit 1's field still inserts a unit (step 4 of 2.3)
    x3 = np.array([1.01, 1.0])
    delta3 = lrn.step(0.1, x3, failure=True)
    assert delta3 == pytest.approx(0.1 + 0.95 * 3.0 - q_before[1, 4])
    assert lrn.itpm.n_units == 3
    assert lrn.itpm.edges == {(0, 2), (1, 2)}  # 1A: u–b' (1), u–b'' (0); 1B: 0–1 removed
    # traces: unit 0's decayed once (λγ), the current pair's set to 1, the new unit's 1
    np.testing.assert_allclose(lrn.itpm.traces[0], [0, 0, LG, 0, 0])
    np.testing.assert_allclose(lrn.itpm.traces[1], [0, 0, 0, 0, 1])
    np.testing.assert_allclose(lrn.itpm.traces[2], [0, 0, 0, 0, 1])
    assert lrn.itpm.q_values[0, 2] == pytest.approx(q_before[0, 2] + 0.1 * delta3 * LG)
    assert lrn.itpm.q_values[1, 4] == pytest.approx(q_before[1, 4] + 0.1 * delta3)


def test_continuous_traces_split_by_the_blend_and_td_uses_blended_q():
    lrn = make("continuous")
    lrn.start(np.array([0.0, 0.0]))
    lrn.itpm.q_values[0] = [1.0, 2.0, 3.0, 2.5, 0.0]
    lrn.step(0.0, np.array([0.01, 0.0]))  # selects the blend at unit 0 for the next step
    right, left = 1 / 2.25, 1 / 3
    norm = 1 + right + left
    assert (lrn.pair.best, lrn.pair.right, lrn.pair.left) == (2, pytest.approx(right), pytest.approx(left))
    assert lrn.action_value == pytest.approx(0.0 + right * 0.5 - left * 0.5)
    q = lrn.itpm.q_values[0].copy()
    q_sa = (q[2] + right * q[3] + left * q[1]) / norm
    delta = lrn.step(0.1, np.array([0.02, 0.0]))
    l2, r2, le2 = continuous_selection(q.tolist())
    assert delta == pytest.approx(0.1 + 0.95 * blended_q(q.tolist(), l2, r2, le2) - q_sa)
    np.testing.assert_allclose(lrn.itpm.traces[0], [0, left / norm, 1 / norm, right / norm, 0])
    np.testing.assert_allclose(
        lrn.itpm.q_values[0], q + 0.1 * delta * np.array([0, left, 1, right, 0]) / norm
    )


@pytest.mark.parametrize("action_mode", ["discrete", "continuous"])
def test_average_reward_td_error_rho_and_beta(action_mode):
    lrn = make(action_mode, "average")
    lrn.start(np.array([0.0, 0.0]))
    lrn.itpm.q_values[0] = [0.0, 0.0, 3.0, 0.0, 0.0]
    q = lrn.itpm.q_values[0].copy()
    best, right, left = continuous_selection(q.tolist()) if action_mode == "continuous" else (2, 0.0, 0.0)
    q_next = blended_q(q.tolist(), best, right, left)
    delta = lrn.step(0.1, np.array([0.01, 0.0]))  # the current pair is the reflex's (Q(i, a) = k_q)
    assert delta == pytest.approx(0.1 - 0.0 + q_next - 3.0)  # δ = z − ρ + Q(i', a') − Q(i, a)
    assert lrn.rho == pytest.approx(0.1 * delta)  # ρ ← ρ + β0 δ (Q-values before this step's update)
    assert lrn.beta == pytest.approx(0.1 / 1.1)  # β ← β / (1 + β)
    rho, beta = lrn.rho, lrn.beta
    q_sa = blended_q(lrn.itpm.q_values[0].tolist(), *lrn.pair[1:])
    delta2 = lrn.step(0.0, np.array([0.02, 0.0]))
    q2 = lrn.itpm.q_values[0] - 0.1 * delta2 * lrn.itpm.traces[0]  # the Q-values before step 2
    b2, r2, le2 = continuous_selection(q2.tolist()) if action_mode == "continuous" else (2, 0.0, 0.0)
    assert delta2 == pytest.approx(0.0 - rho + blended_q(q2.tolist(), b2, r2, le2) - q_sa)
    assert lrn.rho == pytest.approx(rho + beta * delta2)
    assert lrn.beta == pytest.approx(beta / (1 + beta))


def test_rho_is_frozen_on_exploratory_steps():
    lrn = make("discrete", "average")
    lrn.start(np.array([0.0, 0.0]))
    lrn.robot.greedy = False  # as if ε-exploration had picked a non-maximal action
    lrn.step(1.0, np.array([0.01, 0.0]))
    assert (lrn.rho, lrn.beta) == (0.0, 0.1)


@pytest.mark.parametrize("reward_mode", ["discounted", "average"])
def test_terminal_target_and_traces_cleared_at_episode_end(reward_mode):
    lrn = make("discrete", reward_mode)
    lrn.start(np.array([0.0, 0.0]))
    lrn.itpm.q_values[0] = [0.0, 0.0, 2.0, 0.0, 0.0]
    delta = lrn.step(-1.0, np.array([5.0, 5.0]), terminated=True)
    assert delta == pytest.approx(-1.0 - 2.0)  # no bootstrap; ρ = 0 still
    assert lrn.itpm.n_units == 1  # a terminal observation is not classified
    lrn.end_episode()
    assert not lrn.itpm.traces.any() and lrn.unit == -1
    with pytest.raises(RuntimeError, match="before start"):
        lrn.step(0.0, np.zeros(2))


def test_trace_cutoff_changes_results_only_by_float_noise():
    rng = np.random.default_rng(3)
    xs = rng.random((1500, 2)) * 0.6
    zs = rng.choice([0.1, 0.0, -3.0], size=1500)
    fails = rng.random(1500) < 0.02
    runs = []
    for cutoff in (0.0, 1e-10):
        lrn = make("continuous", trace_cutoff=cutoff, receptive_field=0.1)
        lrn.start(xs[0])
        deltas = [lrn.step(z, x, bool(f)) for z, x, f in zip(zs[1:], xs[1:], fails[1:], strict=True)]
        runs.append((lrn, np.array(deltas)))
    (exact, d_exact), (cut, d_cut) = runs
    assert len(cut.robot.active) < len(exact.robot.active)  # the cutoff does keep the active set small
    assert exact.itpm.n_units == cut.itpm.n_units and exact.itpm.edges == cut.itpm.edges
    np.testing.assert_allclose(cut.itpm.q_values, exact.itpm.q_values, rtol=0, atol=1e-9)
    np.testing.assert_allclose(d_cut, d_exact, rtol=0, atol=1e-9)


def test_max_units_stops_insertion_and_warns_once():
    lrn = make(max_units=2)
    lrn.start(np.array([0.0, 0.0]))
    with pytest.warns(RuntimeWarning, match="max_units=2") as record:
        for k in range(1, 6):
            lrn.step(0.0, np.array([k, k], dtype=float))
    assert len(record) == 1 and lrn.itpm.n_units == 2
    assert lrn.unit == 1  # the nearest unit is reused
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lrn.step(0.0, np.array([9.0, 9.0]))


def test_unbiased_initialisation_draws_the_favoured_action():
    lrn = TDLearner(
        2, [-1.0, 0.0, 1.0], "discrete", reflex_index=None, seed=0, **learner_kwargs(receptive_field=0.01)
    )
    lrn.start(np.zeros(2))
    for k in range(1, 60):
        lrn.step(0.0, np.array([k, 0.0]))
    favoured = lrn.itpm.q_values.argmax(axis=1)
    assert set(favoured.tolist()) == {0, 1, 2}


@pytest.mark.parametrize("action_mode", ["discrete", "continuous"])
@pytest.mark.parametrize("reward_mode", ["discounted", "average"])
def test_map_invariants_after_a_random_run(action_mode, reward_mode):
    rng = np.random.default_rng(7)
    lrn = make(action_mode, reward_mode, receptive_field=0.15)
    lrn.start(rng.random(2))
    for t in range(800):
        lrn.step(float(rng.choice([0.1, 0.0, -3.0])), rng.random(2), bool(rng.random() < 0.03))
        if t % 250 == 249:
            lrn.end_episode()
            lrn.start(rng.random(2))
    itpm = lrn.itpm
    for i, j in itpm.edges:
        assert i < j and i in itpm.neighbors(j) and j in itpm.neighbors(i)
    assert all(i not in itpm.neighbors(i) for i in range(itpm.n_units))
    assert np.isfinite(itpm.positions).all() and np.isfinite(itpm.q_values).all()
    assert ((itpm.traces >= 0) & (itpm.traces <= 1)).all()
    assert 2.0 < itpm.mean_degree < 12.0


def test_greedy_actions_do_not_change_the_learner():
    lrn = make("continuous")
    lrn.start(np.array([0.0, 0.0]))
    lrn.itpm.q_values[0] = [1.0, 2.0, 3.0, 2.5, 0.0]
    before = lrn.get_state()
    values, best, inside = lrn.greedy_actions(np.array([[0.05, 0.0], [3.0, 3.0]]))
    assert inside.tolist() == [True, False] and best[0] == 2
    assert values[0] == pytest.approx(0.5 / 2.25 - 0.5 / 3)
    after = lrn.get_state()
    for key, value in before.items():
        np.testing.assert_array_equal(np.asarray(after[key]), np.asarray(value))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("action_mode", ["discrete", "continuous"])
def test_non_finite_observation_is_refused_before_any_change(bad, action_mode):
    lrn = make(action_mode)
    with pytest.raises(NonFiniteObservationError, match="NaN or inf"):
        lrn.start(np.array([bad, 0.0]))  # empty map
    lrn.start(np.array([0.0, 0.0]))
    lrn.step(0.1, np.array([0.05, 0.0]))
    before = lrn.get_state()
    for failure in (False, True):
        with pytest.raises(NonFiniteObservationError, match="NaN or inf"):
            lrn.step(0.1, np.array([0.0, bad]), failure=failure)
    after = lrn.get_state()
    for key, value in before.items():
        if key != "active":
            np.testing.assert_array_equal(np.asarray(after[key]), np.asarray(value))


@pytest.mark.parametrize(
    ("tau", "x_next", "inserted"),
    [
        (0.0, 0.55, False),  # off (the paper): inside the field, no unit
        (0.5, 0.55, True),  # 0.15 from the centre > τ k_r = 0.1, and the reflex turns there: a unit
        (0.5, 0.45, False),  # the reflex acts there as at the centre (both below 0.5)
        (0.9, 0.55, False),  # 0.15 < τ k_r = 0.18: too near the centre
    ],
)
def test_reflex_refinement_inserts_where_the_reflex_changes_inside_a_field(tau, x_next, inserted):
    # 1-D, k_r = 0.2, a reflex that takes action 0 below 0.5 and action 4 from 0.5 on; the first unit at 0.4
    def threshold(x):
        return 0 if float(np.asarray(x).reshape(-1)[0]) < 0.5 else 4

    lrn = TDLearner(
        1, [-1.0, -0.5, 0.0, 0.5, 1.0], "discrete", reflex_index=threshold, seed=0,
        **learner_kwargs(nearest_lr=0.0, neighbor_lr=0.0), reflex_refinement=tau,
    )  # fmt: skip
    lrn.start(np.array([0.4]))
    delta = lrn.step(0.0, np.array([x_next]))
    assert lrn.itpm.n_units == (2 if inserted else 1)
    if inserted:  # the new unit takes the reflex's action at x' (section 2.1), its trace e(u, a') = 1
        assert lrn.unit == 1 and lrn.pair.best == 4
        assert delta == pytest.approx(0.95 * 3.0 - 3.0)  # z + γ Q(u, a') − Q(i, a) with Q = k_q both
        assert lrn.itpm.q_values[1, 4] == pytest.approx(3.0 + 0.1 * delta)


@pytest.mark.parametrize("action_mode", ["discrete", "continuous"])
@pytest.mark.parametrize(("native", "other"), [("<f4", ">f4"), ("<f8", ">f8"), ("<f8", "strided")])
def test_byte_swapped_and_strided_observations_learn_as_native_ones(action_mode, native, other):
    # x' reaches the compiled step as it is only as a native, C-contiguous float32/float64 array; any other
    # (byte-swapped, strided) is converted first, so the map learns the same numbers from it
    rng = np.random.default_rng(3)
    xs, rewards = rng.random((300, 2)), rng.choice([0.1, -1.0], size=300).tolist()
    states = []
    for kind in (native, other):
        if kind == "strided":
            wide = np.repeat(xs, 2, axis=1)  # every other column is xs: a non-contiguous view
            rows = [wide[t, ::2] for t in range(len(xs))]
            assert not rows[0].flags.c_contiguous
        else:
            rows = list(xs.astype(kind))
        lrn = make(action_mode, receptive_field=0.15)
        lrn.start(rows[0])
        for t in range(1, len(rows)):
            lrn.step(rewards[t], rows[t], failure=t % 97 == 0)
        states.append(lrn.get_state())
    assert states[0]["positions"].shape[0] > 5  # the run made a map
    for key in ("positions", "q_values", "traces", "edges"):
        np.testing.assert_array_equal(np.asarray(states[0][key]), np.asarray(states[1][key]))


@pytest.mark.parametrize("action_mode", ["discrete", "continuous"])
def test_an_observation_beyond_the_maps_bound_is_refused_even_inside_a_field(action_mode):
    # a unit at 1e100 (the bound itself) and a field wide enough to hold x' just beyond it: the compiled step
    # leaves x' to the general path, which refuses it before any unit moves there (else the map could not
    # be saved: sb3_cq.map.limits.check_map_state refuses positions beyond ±MAX_ABS_VALUE)
    lrn = make(action_mode, receptive_field=1e99, nearest_lr=1.0)
    lrn.start(np.array([1e100, 0.0]))
    before = lrn.get_state()
    with pytest.raises(NonFiniteObservationError, match=r"beyond ±1e\+100"):
        lrn.step(0.1, np.array([1.0000000000000002e100, 0.0]))
    after = lrn.get_state()
    for key in ("positions", "q_values", "traces", "edges"):
        np.testing.assert_array_equal(after[key], before[key])
    lrn.check_state(after)  # still a state a model file can hold
