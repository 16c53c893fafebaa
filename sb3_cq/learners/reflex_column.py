"""``reflex_as_action`` (beyond the paper): the reflex itself as an (M+1)-th action of every unit.

The paper's unit holds one Q-value per fixed action a_0 .. a_{M−1}; a unit made from the reflex favours the
reflex's action *at its centre* for its whole receptive field. Every diagnosis of issue 20 found the same
gap: about 85-90% of the units keep that action, yet the deployed robot takes the action the reflex would
take in the situation it is in only about half the time, and goes straight far less often than the reflex
there (``benchmarks/results/learner/diagnose*.md``). The options that made the robot act as the reflex does
(``reflex_refinement`` τ, ``reflex_advice`` ω, ``failure_field`` ϕ, ``predict_failure_field`` ϕ_p) each decide
*by a rule* where the reflex acts, and each brought back the reflex's failures.

With ``reflex_as_action`` every unit has one more action, R, "act as the reflex acts in the situation x
itself": the reflex read as one of the M actions (``reflex_index(x)``, exactly the reflex's action on
WallFollowing, whose reflex returns one of the five). Its value Q(i, R) is learnt by TD as any action's
(the traces, δ and ΔQ of section 3 are unchanged: R is a column of Q and of e), so *where* the reflex acts
is learnt, unit by unit: a unit follows the reflex across its field until following it there has cost more
than a fixed action. This is a one-step option in the sense of Sutton, Precup & Singh (1999, "Between MDPs
and semi-MDPs", Artificial Intelligence 112): a fixed controller offered to the learner beside the primitive
actions, valued by the same backups.

- New unit (step 4, section 2.1): Q(u, R) = k_q with e(u, R) = 1, so a fresh unit follows the reflex; the
  reflex's fixed action at the centre gets f k_q, the top of the others' range [0, f k_q] (the paper's
  favoured action kept as the first fallback), the others their paper draws. With ``reflex_action_lead``
  μ > 0 the fixed actions get the paper's own row (the favoured one k_q) and R gets k_q + μ: a unit follows
  the reflex until R has lost μ, then it is the paper's unit. Why: with the first row R starts k_q (1 − f)
  above every fixed action, and learner_options round 14 measured 99% of the units still on R after 10,000
  steps, failing about half as often as the reflex; one failure lowers R by about α |z| in the unit whose
  trace is 1, so μ says after how many failures a unit gives the reflex up (round 15).
- Selection (step 5): discrete mode, ε-greedy over the M+1 values (3.1); continuous mode, l* = argmax over
  the M+1 values (ties to the lowest index): R executes the reflex's action exactly, Q(i, a) = Q(i, R) with
  one trace (as a discrete action); a fixed l* is the section-3.2 blend over the M fixed actions' values.
  A step is greedy when Q(i, a) is the largest of the M+1 (R-learning's ρ, 3.3).
- ``predict`` selects the same way (greedy).
- With ``neighbor_smoothing`` the same selection reads Q̃(x', ·) = Σ_j w_j Q(j, ·) over all M + 1 columns
  (``sb3_cq.map.kernels.smoothed_row_kernel``), and TD credits δ to each Q(j, R) in proportion to w_j, as
  for any action (``sb3_cq.learners.smoothing``).

- ``reflex_yields_at_failures`` (learner_options round 20): at a failure transition, after its TD update,
  every unit j that had a trace before x' closes R's lead over its best fixed action in proportion to its
  trace on R: Q(j, R) ← Q(j, R) − e(j, R) max(0, Q(j, R) − max_a Q(j, a)) (:func:`yield_reflex_lead`). The
  unit that acted last (e = 1) gives the reflex up at once (a tie goes to the fixed action), the earlier
  ones in the share of the failure that TD's traces give them (section 3). Why: a unit with few visits kept
  R's lead through several failures, the furnished room's R units followed the reflex where it fails 23-31
  times an episode (``diagnose-18-WallFollowingFurnished-v1.md``), and with ``neighbor_smoothing`` a
  failure's δ is shared among the blend's units. A unit whose R is at or below its best fixed action is not
  changed, so R is never pushed below the paper's unit.

- ``fixed_action_exploration`` ε_f (continuous mode; learner_options round 24): with probability ε_f step 5
  takes one of the M fixed actions uniformly at random, executed exactly (no blend, one trace), in place of
  the greedy choice: section 3.1's ε-greedy over the fixed actions, which the paper's continuous mode does
  not have. Why: with R a unit's fixed actions other than the one it starts with are never selected, so TD
  never values them; the options that made the robot take the reflex's action left it steering more than
  the reflex (rounds 18 and 23). The draw uses the learner's RNG (one uniform per selection, one integer
  per exploratory step) and is not made in ``predict``. ``ContinuousActionQ`` also takes an SB3 schedule
  of the remaining progress (``set_fixed_action_exploration``).
- ``fixed_action_exploration_radius`` r_f (learner_options round 30): the exploratory step draws uniformly
  among the fixed actions at most r_f steps from the one the greedy choice executes (the reflex's action
  index where R leads, else the blend's best l), that one excluded (:func:`near_action`; the uniform draw
  comes after the greedy selection, so it costs one reflex call more where R leads). Noise around the
  executed action, the issue's "noise around the blended action in continuous mode". Why: round 24's
  uniform draws turned up to 60° away from the executed action; each draw that ended in a failure made a
  unit that turned over its whole field (46 units without ε_f, up to 703 with it). A small r_f tries the
  corrections next to the executed action, which round 29's diagnosis (``steering-29.md``) says the map
  never values: the five fixed actions have no correction inside the straight band |a| <= 5°, and with
  finer ones (``n_actions``) a new unit favours only the reflex's choice.
- ``fixed_action_optimism`` (learner_gym round 40): the first ε_f draw of a fixed action in a unit raises
  its Q-value to the unit's Q(i, R) if it is below (:func:`lift_untried`): optimistic initial values
  relative to the unit's own (Sutton & Barto 2018, section 2.6). With the paper's α an action tried a few
  times stays near its start in [0, f k_q] while Q(i, R) has grown with the task's returns, so an ε_f draw
  alone never makes it the unit's choice; lifted, it is taken greedily (ties go to the fixed action) until
  TD has valued it below R. The draws are counted in ``itpm.visits`` (saved with the learner's state).
- ``fixed_action_sample_average`` (learner_gym round 44): the TD update of an ε_f step moves Q(i, a) by
  δ / N(i, a), N the ε_f steps from it in the unit so far, while that is more than α
  (:func:`average_explored`): the sample-average rate for an action's first tries (Sutton & Barto 2018,
  section 2.4), then the paper's α (N counts those updates).
  Why: with α = 0.019 an action tried a dozen times has moved a fifth of the way from its start in
  [0, f k_q] (``gym-diagnose-40.md``); averaged, its first tries value it at once, and unlike
  ``fixed_action_optimism`` nothing is taken greedily before it has been tried.

Each robot keeps ``reflex_choice``, the reflex's action index in its current situation when its pair is R
(else −1), saved with the model. Every step calls the reflex once and takes the learner's Python path. Not
combined with ``exploration_bonus``, replay or ``reflex_advice``, nor with ``reflex="none"`` (refused by
name, ``sb3_cq.common.validation``). docs/algorithm.md, "Options beyond the
paper".
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sb3_cq.learners.parts import LearnerParts

if TYPE_CHECKING:
    from sb3_cq.learners.robot import Robot

from sb3_cq.learners.selection import blended_q, continuous_selection, discrete_selection, greedy_index
from sb3_cq.map.kernels import Pair, smoothed_row_kernel

__all__ = [
    "ReflexColumnMixin",
    "ReflexSelection",
    "average_explored",
    "lift_untried",
    "near_action",
    "reflex_column_row",
    "yield_reflex_lead",
]


class ReflexSelection(NamedTuple):
    """Step 5 over the M fixed actions and the reflex's column R."""

    pair: Pair  # (i', a'): a'.best = M for R
    greedy: bool  # Q(i', a') is the largest of the M+1
    q_value: float  # Q(i', a') (the section-3.2 blend for a fixed continuous action)
    reflex_choice: int  # the reflex's action index at x' when a' is R, else -1


def reflex_column_row(
    n_actions: int,
    favoured: int,
    initial_q: float,
    other_q_fraction: float,
    rng: np.random.Generator,
    lead: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """A new unit's Q-values and traces with the reflex's column (section 2.1, read for R).

    :param n_actions: M, the fixed actions (the row has M + 1 entries, R last)
    :param favoured: the reflex's fixed action at the unit's centre
    :param initial_q: k_q, given to R (None lead) or to the favoured fixed action (lead μ)
    :param other_q_fraction: f: the fixed actions drawn in [0, f k_q] as the paper's, the favoured at f k_q
        (None lead) or at k_q (lead μ: the paper's own row)
    :param rng: the learner's RNG (M draws, as the paper's unit)
    :param lead: μ > 0 (``reflex_action_lead``): R at k_q + μ over the paper's row; −μ (a unit made at a
        failure state with ``reflex_lead_at_failures=False``): R at k_q − μ, the paper's unit first; None:
        R at k_q
    :return: (Q(u, ·), e(u, ·)), both of length M + 1
    """
    top = initial_q * other_q_fraction
    q_row = np.empty(n_actions + 1)
    q_row[:n_actions] = rng.uniform(0.0, top, size=n_actions)
    # the reflex's action at the centre: the first fallback (f k_q), or the paper's favourite (k_q)
    q_row[favoured] = top if lead is None else initial_q
    q_row[n_actions] = initial_q if lead is None else initial_q + lead  # a new unit follows the reflex
    trace_row = np.zeros(n_actions + 1)
    trace_row[n_actions] = 1.0  # e(u, R) = 1 (3.1)
    return q_row, trace_row


def yield_reflex_lead(q: np.ndarray, traces: np.ndarray, units: np.ndarray) -> None:
    """At a failure, each given unit closes R's lead over its best fixed action in proportion to its trace on
    R (``reflex_yields_at_failures``): Q(j, R) ← Q(j, R) − min(1, e(j, R)) max(0, Q(j, R) − max_a Q(j, a)).

    :param q: Q(i, ϱ), shape (units, M + 1), R last; changed in place
    :param traces: e(i, ϱ), the same shape
    :param units: the units j that had a trace before the failure state x' (not a unit inserted at x')
    """
    rows = q[units]
    lead = np.maximum(rows[:, -1] - rows[:, :-1].max(axis=1), 0.0)
    share = np.clip(traces[units, -1], 0.0, 1.0)  # e(j, R) (replacing traces: at most 1)
    q[units, -1] = rows[:, -1] - share * lead


def lift_untried(q: np.ndarray, visits: np.ndarray, unit: int, tried: int, reflex_column: int) -> None:
    """``fixed_action_optimism``: count ε_f's draw of fixed action ``tried`` in ``unit`` (N(i, a) += 1) and,
    on its first draw there, raise Q(i, a) to Q(i, R) (column ``reflex_column``) if it is below. In place;
    a later draw, or an action already at or above R, changes only the count."""
    if visits[unit, tried] == 0.0:
        q[unit, tried] = max(q[unit, tried], q[unit, reflex_column])
    visits[unit, tried] += 1.0


def average_explored(
    q: np.ndarray, visits: np.ndarray, unit: int, tried: int, delta: float, learning_rate: float
) -> None:
    """``fixed_action_sample_average``, after the TD update of an ε_f step from (``unit``, ``tried``): count
    it (N(i, a) += 1 in ``visits``); that update moved Q(i, a) by α δ (its trace is 1), so while 1 / N > α add
    (1 / N − α) δ: Q(i, a) has moved by δ / N, the sample-average rate (Sutton & Barto 2018, section 2.4),
    and after its N-th such update Q(i, a) is the mean of their N TD targets when nothing else changed it.
    In place. Counted at the update, not at the draw, so a draw of the same action at x' (made before this
    update, step 5 before 6) is not counted yet."""
    visits[unit, tried] += 1.0
    n = visits[unit, tried]
    if 1.0 / n > learning_rate:
        q[unit, tried] += (1.0 / n - learning_rate) * delta


def near_action(centre: int, radius: int, n_actions: int, rng: np.random.Generator) -> int:
    """A fixed action drawn uniformly among those at most ``radius`` steps from ``centre``, itself excluded
    (``fixed_action_exploration_radius`` r_f): one ``rng.integers`` over the candidates in increasing order.

    :param centre: the fixed action the greedy choice executes (the reflex's action index when it is R)
    :param radius: r_f >= 1
    :param n_actions: M
    :param rng: the learner's RNG
    """
    candidates = [
        a for a in range(max(0, centre - radius), min(n_actions, centre + radius + 1)) if a != centre
    ]
    return candidates[int(rng.integers(len(candidates)))]


class ReflexColumnMixin(LearnerParts):
    """The ``reflex_as_action`` calls of ``sb3_cq.learners.td.TDLearner``."""

    if TYPE_CHECKING:  # defined by TDLearner, which this mixin is part of
        robot: Robot
        neighbor_smoothing: float
        reflex_lead_at_failures: bool
        reflex_action_lead: float | None
        initial_q: float
        other_q_fraction: float
        fixed_action_exploration: float
        fixed_action_exploration_radius: int | None
        fixed_action_optimism: bool
        fixed_action_sample_average: bool
        _predict_blend: tuple | None

    def _add_reflex_unit(self, x: np.ndarray, favoured: int, failure: bool) -> int:
        # step 4 with R's column: Q(u, R) = k_q (+ μ) over the fixed actions' row (reflex_column_row),
        # e(u, R) = 1; a unit made at a failure state with reflex_lead_at_failures=False: R at k_q − μ below
        # the paper's row, e(u, a') = 1 on the reflex's fixed action (3.1)
        leads, lead = self._reflex_leads(failure), self.reflex_action_lead
        if not leads and lead is not None:
            lead = -lead
        q_row, trace_row = reflex_column_row(
            self.n_actions, favoured, self.initial_q, self.other_q_fraction, self.rng, lead
        )
        if not leads:
            trace_row[:] = 0.0
            trace_row[favoured] = 1.0
        return self.itpm.add_unit(x, q_row, trace_row)

    def set_fixed_action_exploration(self, fixed_action_exploration: float) -> None:
        """Make ε_f = ``fixed_action_exploration`` the chance of a random fixed action from the next step."""
        self.fixed_action_exploration = float(fixed_action_exploration)

    def _yield_reflex(self, n_old: int) -> None:
        # reflex_yields_at_failures, after a failure transition's TD update: the robot's first n_old active
        # units (those with a trace before x'; a unit inserted at x' comes after them) close R's lead
        units = self.robot.active_buf[:n_old]
        if len(units):
            yield_reflex_lead(self.itpm.arrays.q, self.itpm.arrays.traces, units)

    def _reflex_leads(self, failure: bool) -> bool:
        # whether a unit made now (at a failure state or not) starts on R: always, unless
        # reflex_lead_at_failures is False and it is made at a failure state (then R is at k_q − μ)
        return self.reflex_lead_at_failures or not failure

    def _smoothed_row(
        self, nearest: int, second: int, x: np.ndarray, blend: tuple | None = None
    ) -> np.ndarray:
        # with neighbor_smoothing: Q̃(x, ·) = Σ_j w_j Q(j, ·) over b' and its neighbours, all M + 1 columns,
        # written into ``blend`` (the robot's next blend; predict's scratch blend when given). As
        # SmoothingMixin._select_smoothed does, rule 1D's edge b'–b'' is made first while learning
        if blend is None:
            blend = self.robot.next_blend
            self.itpm.add_edge(nearest, second)
        assert blend is not None
        self.itpm.neighborhood(nearest, x, self.neighbor_smoothing, blend)
        smoothed_row_kernel(self.itpm.arrays.q, blend)
        return blend[3][0]

    def _select_with_reflex(
        self, unit: int, x_env: np.ndarray, explore: bool = True, q: np.ndarray | None = None
    ) -> ReflexSelection:
        # step 5 over Q(i', ·) (or the given row, Q̃(x', ·) with neighbor_smoothing) with R as column M;
        # explore=False: the greedy action (predict)
        assert self.reflex_index is not None  # ContinuousActionQ refuses reflex_as_action without a reflex
        m = self.n_actions
        q = self.itpm.q_values[unit] if q is None else q
        if self.continuous:
            epsilon = self.fixed_action_exploration if explore else 0.0
            radius = self.fixed_action_exploration_radius
            explores = epsilon > 0.0 and self.rng.random() < epsilon
            if explores and radius is None:  # ε_f: a fixed action at random, exactly
                tried = int(self.rng.integers(m))
                return self._explored(unit, tried, q)
            chosen = self._greedy_with_reflex(unit, x_env, q)
            if explores:  # r_f: a fixed action near the one the greedy choice executes
                assert radius is not None
                centre = chosen.reflex_choice if chosen.reflex_choice >= 0 else chosen.pair.best
                return self._explored(unit, near_action(centre, radius, m, self.rng), q)
            return chosen
        best, greedy = discrete_selection(q, self.exploration_rate if explore else 0.0, self.rng)
        choice = int(self.reflex_index(x_env)) if best == m else -1
        return ReflexSelection(Pair(unit, best, 0.0, 0.0), bool(greedy), float(q[best]), choice)

    def _explored(self, unit: int, tried: int, q: np.ndarray) -> ReflexSelection:
        # an ε_f step: fixed action ``tried`` executed exactly, one trace; with fixed_action_optimism its
        # first draw in the unit lifts Q(i, tried) to Q(i, R) (lift_untried), so greedy steps then take it
        # (a tie goes to the fixed action) until TD has valued it below R
        if self.fixed_action_optimism:  # counts the draw too
            lift_untried(self.itpm.arrays.q, self.itpm.arrays.visits, unit, tried, self.n_actions)
        return ReflexSelection(Pair(unit, tried, 0.0, 0.0), False, float(q[tried]), -1)

    def _greedy_with_reflex(self, unit: int, x_env: np.ndarray, q: np.ndarray) -> ReflexSelection:
        # continuous step 5 without exploration: R (argmax over the M + 1, ties to the lowest index) executes
        # the reflex's action exactly with one trace; a fixed l* is the section-3.2 blend of the M fixed ones
        assert self.reflex_index is not None
        m = self.n_actions
        if greedy_index(q) == m:
            choice = int(self.reflex_index(x_env))
            return ReflexSelection(Pair(unit, m, 0.0, 0.0), True, float(q[m]), choice)
        fixed = q[:m]
        best, right, left = continuous_selection(fixed, self.blend_scale)
        value = blended_q(fixed, best, right, left) if right or left else float(fixed[best])
        return ReflexSelection(Pair(unit, best, right, left), True, value, -1)
