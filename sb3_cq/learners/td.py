"""Action selection and the four TD rules of Millán, Posenato & Dedieu (2002), section 3, on an ITPM.

numpy only (no SB3, no torch; the compiled kernels are run by the map). `TDLearner` runs the paper's
general learning algorithm (section 2.3) one transition at a time: it classifies each new situation x'
with the map (inserting a unit from the reflex when x' is outside the nearest receptive field or is a
failure state), selects the next action a' (discrete ε-greedy, section 3.1, or the continuous blend,
section 3.2), applies the TD update (discounted Sarsa(λ), sections 3.1-3.2, or R-learning, section 3.3)
with replacing eligibility traces, and applies the self-organising rules (section 2.2).

The readings of the passages the paper leaves open (trace replacement, when ρ is updated, the first
step of an episode, truncation, ``max_units``, unbiased initialisation, the trace cutoff) are listed in
docs/algorithm.md, "Readings of the paper's ambiguous passages"; each is tested in ``tests/test_learners.py``.

The compiled kernels live in ``sb3_cq.map.kernels`` and are run by the map (``ITPM.step_inside`` for the
common step); selection in ``sb3_cq.learners.selection``; saving and restoring a learner in
``sb3_cq.learners.state``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence

import numpy as np

from sb3_cq.learners.advice import AdviceMixin
from sb3_cq.learners.fields import field_radius
from sb3_cq.learners.greedy import GreedyMixin
from sb3_cq.learners.reflex_column import ReflexColumnMixin, average_explored
from sb3_cq.learners.replay import ReplayBuffer
from sb3_cq.learners.robot import NonFiniteObservationError, Perception, Robot
from sb3_cq.learners.selection import blended_action, blended_q, continuous_selection, discrete_selection
from sb3_cq.learners.smoothing import SmoothingMixin
from sb3_cq.learners.state import (
    BIT_GENERATORS,
    MAX_ROBOTS,
    PRUNE_EVERY,
    STATE_KEYS,
    LearnerStateMixin,
)
from sb3_cq.learners.unit_selection import UnitSelectionMixin
from sb3_cq.map.itpm import ITPM, STEP_NEEDS_GENERAL_PATH
from sb3_cq.map.kernels import NO_PAIR, STEP_EXPLORED, Pair, TDRule, needs_new_unit
from sb3_cq.map.limits import MAX_ABS_VALUE, InvalidMapStateError

__all__ = [
    "ACTION_MODES",
    "BIT_GENERATORS",
    "MAX_ROBOTS",
    "REWARD_MODES",
    "STATE_KEYS",
    "TRACE_CUTOFF",
    "InvalidMapStateError",
    "NonFiniteObservationError",
    "Pair",
    "Robot",
    "TDLearner",
    "blended_action",
    "blended_q",
    "continuous_selection",
    "discrete_selection",
]

_NATIVE_FLOATS = frozenset({np.dtype(np.float32), np.dtype(np.float64)})  # the x' _map_input passes as it is

TRACE_CUTOFF = 1e-10

ACTION_MODES = ("continuous", "discrete")
REWARD_MODES = ("discounted", "average")


class TDLearner(
    AdviceMixin, ReflexColumnMixin, SmoothingMixin, UnitSelectionMixin, GreedyMixin, LearnerStateMixin
):
    """
    The general learning algorithm of section 2.3 with the RL methods of section 3, on an ITPM.

    Use: ``start(x0)`` at the beginning of an episode, then ``step(z, x', failure)`` after every
    environment step (``terminated=True`` on a true terminal state), ``end_episode()`` when the episode
    ends (after the last ``step``). The action to take next is ``action_value`` (in the units of
    ``actions``) or ``action_index`` (the discrete action l, or the reflex's action).

    :param obs_dim: Dimension D of the observations.
    :param actions: The values a_0 < ... < a_{M−1} of the M discrete actions (ordered).
    :param action_mode: "continuous" (section 3.2) or "discrete" (section 3.1).
    :param reward_mode: "discounted" (Sarsa(λ), 3.1-3.2) or "average" (R-learning, 3.3).
    The hyperparameters have no defaults here: the paper's Table 1 is written once, as the defaults of
    ``sb3_cq.ContinuousActionQ``.

    :param learning_rate: α, the TD learning rate (the caller may change ``learning_rate`` before each step).
    :param receptive_field: k_r, the radius of every unit's receptive field.
    :param initial_q: k_q, the Q-value of the reflex action in a new unit.
    :param nearest_lr: δ, the rate at which the nearest unit moves toward x'.
    :param neighbor_lr: δ_r, the rate at which its neighbours move.
    :param exploration_rate: ε of the discrete methods; unused in continuous mode.
    :param trace_decay: λ.
    :param gamma: γ; traces decay by λγ in every variant.
    :param average_reward_lr: β0, the initial R-learning rate.
    :param reflex_index: Maps an observation (D,) to the index of the reflex's discrete action; None for
        unbiased initialisation (docs/algorithm.md).
    :param max_units: Cap on the number of units (None: unbounded).
    :param seed: Seed of the learner's single RNG (Q initialisation of new units, ε-exploration).
    :param trace_cutoff: Traces below this are set to 0 and no longer updated (0 keeps every trace).
    :param other_q_fraction: f: a new unit's other Q-values are drawn from [0, f k_q] (section 2.1: f = 1/2).
    :param observation_scale: Per-dimension scale s (D,): the map works on x / s, so that k_r and the unit
        positions are in units of s (None: raw observation units, as in the paper). The reflex always
        sees the raw observation.
    :param blend_scale: κ in [0, 1]: the section-3.2 blend weights are κ / (2 + d²) (the paper: κ = 1); the
        caller may change it before each step (``set_blend_scale``).
    :param reflex_refinement: τ in [0, 1) (0: the paper): also insert a unit at x' when x' lies in b''s
        field farther than τ k_r from its centre and the reflex acts otherwise at x' than at the centre
        (``_reflex_disagrees``). Needs a reflex; every step then takes the Python path.
    :param neighbor_smoothing: ς >= 0 (0: the paper): Q read as a normalised Gaussian blend over the nearest
        unit and its ITPM neighbours, δ credited in proportion to the weights (``sb3_cq.learners.smoothing``).
    :param exploration_bonus: c >= 0 (0: the paper): step 5 selects by the optimistic scores
        Q(i, ϱ) + c / √(1 + N(i, ϱ)) in place of Q(i, ϱ), N(i, ϱ) counting how often ϱ was selected in unit i
        (``sb3_cq.map.kernels.optimistic_select_kernel``; the counts are kept while c > 0, in ``itpm.visits``,
        and saved with the state); the caller may change it before each step (``set_exploration_bonus``).
    :param replay_size: K (0: the paper): each robot keeps its last K transitions (sb3_cq.learners.replay,
        Lin 1992).
    :param replay_updates: n (0: the paper): after each step, n stored transitions drawn with the learner's
        RNG are replayed as one-step updates of Q at their nearest units (no move, unit, edge, trace or ρ).
    :param insert_at_failures: a unit at every failure state x' (True: the paper's step 4), else only outside.
    :param insert_at_exploratory_failures: False: a failure state reached by a non-greedy action (ε, ε_f, the
        count bonus) inserts a unit only outside every field (True: as any failure state).
    :param failure_field: ϕ in (0, 1] (1: the paper): ϕ k_r, the field of a unit made at a failure state.
    :param predict_failure_field: ϕ_p in (0, 1], or None (ϕ): that field in ``greedy_actions`` alone.
    :param reflex_advice: ω >= 0 (0: the paper): selection on Q + Φ and TD on the shaped error, with the
        look-ahead advice Φ(x, ϱ) = ω at the reflex's action in x (``sb3_cq.learners.advice``, Wiewiora et
        al. 2003). Needs a reflex; every step then takes the Python path.
    :param reflex_as_action: (False: the paper) every unit gets an (M+1)-th action R, the reflex's action in
        the situation itself, valued by TD as any action (``sb3_cq.learners.reflex_column``); the map's Q and
        traces then have M + 1 columns. Needs a reflex; every step then takes the Python path.
    :param reflex_action_lead: μ > 0 or None: with ``reflex_as_action``, a new unit's R at k_q + μ over the
        paper's own row (None: R at k_q, the reflex's fixed action at f k_q).
    :param reflex_lead_at_failures: False (with μ): a unit made at a failure state gets R at k_q − μ, so it
        starts as the paper's unit (True: R leads in every new unit).
    :param reflex_yields_at_failures: with ``reflex_as_action``, a failure closes R's lead over each unit's
        best fixed action in proportion to its trace on R (``reflex_column.yield_reflex_lead``).
    :param fixed_action_exploration: ε_f in [0, 1] (continuous mode with ``reflex_as_action``): the chance
        that step 5 takes one of the M fixed actions at random, executed exactly (``reflex_column``).
    :param fixed_action_exploration_radius: r_f >= 1 or None: ε_f draws among the fixed actions at most r_f
        steps from the action the greedy choice executes, itself excluded (None: all M).
    :param fixed_action_optimism: with ε_f, the first draw of a fixed action in a unit raises its Q-value to
        the unit's Q(i, R) if it is below (``reflex_column``; the draws counted in ``itpm.visits``).
    :param fixed_action_sample_average: with ε_f, an ε_f step's TD update moves Q(i, a) by δ / N(i, a) while
        that is more than α (``reflex_column.average_explored``; N counted in ``itpm.visits``).
    """

    def __init__(
        self,
        obs_dim: int,
        actions: Sequence[float],
        action_mode: str = "continuous",
        reward_mode: str = "discounted",
        *,
        learning_rate: float,
        receptive_field: float,
        initial_q: float,
        nearest_lr: float,
        neighbor_lr: float,
        exploration_rate: float,
        trace_decay: float,
        gamma: float,
        average_reward_lr: float,
        other_q_fraction: float,
        reflex_index: Callable[[np.ndarray], int] | None = None,
        max_units: int | None = None,
        seed: int | None = None,
        trace_cutoff: float = TRACE_CUTOFF,
        observation_scale: Sequence[float] | None = None,
        blend_scale: float = 1.0,
        reflex_refinement: float = 0.0,
        neighbor_smoothing: float = 0.0,
        exploration_bonus: float = 0.0,
        replay_size: int = 0,
        replay_updates: int = 0,
        reflex_advice: float = 0.0,
        predict_failure_field: float | None = None,
        insert_at_failures: bool = True,
        insert_at_exploratory_failures: bool = True,
        failure_field: float = 1.0,
        reflex_as_action: bool = False,
        reflex_action_lead: float | None = None,
        reflex_lead_at_failures: bool = True,
        reflex_yields_at_failures: bool = False,
        fixed_action_exploration: float = 0.0,
        fixed_action_exploration_radius: int | None = None,
        fixed_action_optimism: bool = False,
        fixed_action_sample_average: bool = False,
    ) -> None:
        if action_mode not in ACTION_MODES:
            raise ValueError(f"unknown action_mode {action_mode!r}: expected one of {ACTION_MODES}")
        if reward_mode not in REWARD_MODES:
            raise ValueError(f"unknown reward_mode {reward_mode!r}: expected one of {REWARD_MODES}")
        self.actions = [float(a) for a in actions]
        self._actions_arr = np.array(self.actions, dtype=np.float64)
        self.n_actions = len(self.actions)
        self.continuous = action_mode == "continuous"
        self.average = reward_mode == "average"
        self.action_mode, self.reward_mode = action_mode, reward_mode
        self.initial_q = float(initial_q)  # k_q
        self.other_q_fraction = float(other_q_fraction)  # the others' Q in [0, f k_q]; paper: f = 1/2
        self.exploration_rate = float(exploration_rate)  # ε
        self.trace_decay = float(trace_decay)  # λ
        self.gamma = float(gamma)  # γ
        self.average_reward_lr = float(average_reward_lr)  # β0
        self.trace_cutoff = float(trace_cutoff)
        self.reflex_index = reflex_index
        self.reflex_refinement = float(reflex_refinement)  # τ
        self.neighbor_smoothing = float(neighbor_smoothing)  # ς
        self._smoothing = self.neighbor_smoothing > 0.0
        self.reflex_as_action = bool(reflex_as_action)  # sb3_cq.learners.reflex_column (the paper: False)
        self.reflex_column = self.n_actions if self.reflex_as_action else -1  # R's column of Q, or -1
        self.reflex_action_lead = None if reflex_action_lead is None else float(reflex_action_lead)  # μ
        self.reflex_lead_at_failures = bool(reflex_lead_at_failures)  # R's lead in units made at failures
        self.reflex_yields_at_failures = bool(reflex_yields_at_failures)  # a failure closes R's lead
        self.fixed_action_exploration = float(fixed_action_exploration)  # ε_f (the paper: 0)
        radius = fixed_action_exploration_radius  # r_f: ε_f's draws near the greedy action (None: all M)
        self.fixed_action_exploration_radius = None if radius is None else int(radius)
        self.fixed_action_optimism = bool(fixed_action_optimism)  # an ε_f draw's first lift to Q(i, R)
        self.fixed_action_sample_average = bool(fixed_action_sample_average)  # ε_f steps' rate δ / N
        self._columns = self.n_actions + self.reflex_as_action  # of Q, the traces and the blends' rows
        self._predict_blend = self._robot_blends(self._columns)[0] if self._smoothing else None
        self.exploration_bonus = float(exploration_bonus)  # c
        # N(i, ϱ) kept (and saved) once c > 0, or with fixed_action_optimism / fixed_action_sample_average
        # (ε_f's draws of each action)
        drawn = self.fixed_action_optimism or self.fixed_action_sample_average
        self.counts_visits = self.exploration_bonus > 0.0 or drawn
        self.replay_size = int(replay_size)  # K (sb3_cq.learners.replay; the paper: 0)
        self.replay_updates = int(replay_updates)  # n
        self.reflex_advice = float(reflex_advice)  # ω (sb3_cq.learners.advice; the paper: 0)
        self._advised = self.reflex_advice > 0.0
        self.insert_at_failures = bool(insert_at_failures)  # step 4 at failure states (the paper: True)
        self.insert_at_exploratory_failures = bool(insert_at_exploratory_failures)  # after a non-greedy a too
        self.failure_field = float(failure_field)  # ϕ (sb3_cq.learners.fields; the paper: 1)
        self.predict_failure_field = None if predict_failure_field is None else float(predict_failure_field)
        self._predict_phi = (
            self.failure_field if predict_failure_field is None else float(predict_failure_field)
        )
        self.records_failures = min(self.failure_field, self._predict_phi) < 1.0  # made_at_failure kept
        # the options whose steps take the Python path (decided once, not at every step)
        self._python_path = (
            self.reflex_refinement > 0.0 or self._advised or self.failure_field < 1.0 or self.reflex_as_action
        )
        self.made_at_failure: list[bool] = []  # per unit, while ϕ or ϕ_p < 1
        self.set_blend_scale(blend_scale)
        self.observation_scale = None if observation_scale is None else [float(v) for v in observation_scale]
        self._inv_scale = None
        if self.observation_scale is not None:
            scale = np.asarray(self.observation_scale, dtype=np.float64)
            if scale.shape != (obs_dim,) or not np.all(np.isfinite(scale)) or not np.all(scale > 0):
                raise ValueError(
                    f"observation_scale must be {obs_dim} finite numbers > 0 (one per observation "
                    f"dimension), got {self.observation_scale}"
                )
            self._inv_scale = 1.0 / scale
        self.itpm = ITPM(
            obs_dim,
            self._columns,  # the M actions, and R's column (reflex_as_action)
            receptive_field=receptive_field,
            nearest_lr=nearest_lr,
            neighbor_lr=neighbor_lr,
            max_units=max_units,
        )
        self.rng = np.random.default_rng(seed)
        self.learning_rate = float(learning_rate)  # α; the caller may change it before each step (a schedule)
        self.rho = 0.0  # ρ, the average reward estimate (3.3), starts at 0
        self.beta = self.average_reward_lr  # β, starts at β0
        self.max_units_warned = False
        # several robots on one map (n_envs > 1): robots[k] is robot k's state; ``robot`` the one stepped
        self.robots = [self._new_robot()]
        self.robot = self.robots[0]

    def set_blend_scale(self, blend_scale: float) -> None:
        """Make κ = ``blend_scale`` the scale of the section-3.2 blend weights from the next step on."""
        self.blend_scale = float(blend_scale)  # κ
        self.td_rule = TDRule(
            self.trace_decay * self.gamma,
            self.gamma,
            self.average,
            self.continuous,
            self._actions_arr,
            self.blend_scale,
            self.exploration_bonus,
        )
        self._td = tuple(self.td_rule)  # the kernels' plain-tuple form (sb3_cq.map.kernels: why)

    def set_exploration_bonus(self, exploration_bonus: float) -> None:
        """Make c = ``exploration_bonus`` the coefficient of the count bonus c / √(1 + N(i, ϱ)) of step 5's
        selection from the next step on (0: the paper's selection; the counts stop while c = 0)."""
        self.exploration_bonus = float(exploration_bonus)  # c
        self.counts_visits = self.counts_visits or self.exploration_bonus > 0.0
        self.set_blend_scale(self.blend_scale)

    # ------------------------------------------------------------ the current pair, read-only
    @property
    def pair(self) -> Pair:
        """The current robot's pair (i, a): ``pair.best`` is the discrete action l (the reflex's in a new
        unit), ``pair.right`` / ``pair.left`` the section-3.2 blend weights (0 in discrete mode)."""
        return self.robot.pair

    @property
    def unit(self) -> int:
        """i, the unit of the current pair (-1: no current situation)."""
        return self.robot.pair.unit

    @property
    def greedy(self) -> bool:
        """Whether the current action was greedy."""
        return self.robot.greedy

    @property
    def action_value(self) -> float:
        """The action to take next, in the units of ``actions``."""
        return self.robot.action_value

    # ------------------------------------------------------------ several robots, one map
    @property
    def n_robots(self) -> int:
        """The number of robots (envs) sharing this map, each with its own current pair and traces."""
        return len(self.robots)

    def _new_robot(self) -> Robot:
        replay = ReplayBuffer(self.replay_size, self.itpm.obs_dim) if self.replay_size else None
        blend, following = self._robot_blends(self._columns) if self._smoothing else (None, None)
        return Robot(action_value=self.actions[0], replay=replay, blend=blend, next_blend=following)

    def set_n_robots(self, n: int) -> None:
        """Share the map between ``n`` robots. Each robot has its own current pair (unit, action, blend
        weights) and its own eligibility traces; the map (positions, Q-values, edges), ρ, β and the RNG are
        shared. New robots start with no current situation (call ``start`` for each)."""
        if not isinstance(n, int) or n < 1:
            raise ValueError(f"the number of robots sharing the map must be an int >= 1, got {n!r}")
        self.use_robot(0)
        self.robots = self.robots[:n] + [self._new_robot() for _ in range(n - len(self.robots))]

    def use_robot(self, k: int) -> None:
        """Make robot ``k`` the current one: ``start``, ``step``, ``end_episode`` and ``action_value`` then
        concern it. Switching keeps every robot's state exactly (one robot: nothing ever switches)."""
        robot = self.robots[k] if 0 <= k < len(self.robots) else None
        if robot is None:
            raise IndexError(f"robot {k} does not exist: the map is shared by {len(self.robots)} robots")
        if robot is self.robot:
            return
        # the map holds the stepped robot's traces (padded with zeros when it grew meanwhile)
        traces = robot.traces if robot.traces is not None else self.itpm.new_traces()
        self.robot.traces = self.itpm.use_traces(traces)
        robot.traces = None
        self.robot = robot

    # ------------------------------------------------------------ primitives
    def _map_input(self, x: np.ndarray) -> np.ndarray:
        # the situation in the map's space: divided by observation_scale when one is set (the reflex always
        # sees the observation as the env returned it). A float32 or float64 array is used as it is: the
        # kernels promote each float32 value to float64 exactly before any arithmetic, so the results are
        # those of a float64 copy, without the copy
        if self._inv_scale is None and type(x) is np.ndarray and x.dtype in _NATIVE_FLOATS:
            return x  # (a byte-swapped float32/float64 is not in _NATIVE_FLOATS: it is converted below)
        x64 = np.asarray(x, dtype=np.float64)
        return x64 if self._inv_scale is None else x64 * self._inv_scale

    def _new_unit(self, x: np.ndarray, x_env: np.ndarray, failure: bool = False) -> tuple[int, int]:
        # step 4 / section 2.1: a unit at x' whose greedy action is the reflex's a' (the reflex sees the
        # observation exactly as the env returned it)
        k_q = self.initial_q
        favoured = (
            int(self.rng.integers(self.n_actions))
            if self.reflex_index is None
            else int(self.reflex_index(x_env))
        )
        if self.reflex_as_action:  # with R's column (sb3_cq.learners.reflex_column)
            return self._add_reflex_unit(x, favoured, failure), favoured
        # the others uniform in [0, k_q/2] (section 2.1), or [0, f k_q] with other_q_fraction f
        q_row = self.rng.uniform(0.0, k_q * self.other_q_fraction, size=self.n_actions)
        q_row[favoured] = k_q  # Q(u, a') = k_q
        trace_row = np.zeros(self.n_actions)
        trace_row[favoured] = 1.0  # e(u, a') = 1, the others 0 (3.1)
        return self.itpm.add_unit(x, q_row, trace_row), favoured

    def _perceive(self, x: np.ndarray, failure: bool, x_env: np.ndarray) -> Perception:
        # steps 3-5: classify x', inserting a unit from the reflex when needed, and select a' (with Q(i', a'))
        itpm = self.itpm
        b1, dist, b2 = itpm.nearest_two(x)
        if b1 < 0 and (itpm.n_units or not np.isfinite(x).all()):
            raise NonFiniteObservationError(f"the observation contains NaN or inf: {x!r}")
        if float(np.abs(x).max()) > MAX_ABS_VALUE:  # a unit made or moved there: a map no file could hold
            raise NonFiniteObservationError(
                f"the observation holds values beyond ±{MAX_ABS_VALUE:g} in the map: {x_env!r:.200}"
            )
        field = field_radius(self.made_at_failure, b1, self.failure_field, itpm.receptive_field)  # k_r, ϕ k_r
        at_failure = failure and self.insert_at_failures  # step 4's failure condition (the paper: always)
        if not (self.insert_at_exploratory_failures or self.robot.greedy):  # a' follows a non-greedy a
            at_failure = False  # the exploration's failure, not a gap in the map: only outside every field
        if needs_new_unit(b1, dist, field, at_failure) or self._reflex_disagrees(b1, dist, x_env):
            full = itpm.full_reason
            if full is not None:
                if not self.max_units_warned:
                    self.max_units_warned = True
                    warnings.warn(
                        f"the map is full ({itpm.n_units} units, {full}): no more units are inserted; the "
                        "nearest unit is reused instead",
                        RuntimeWarning,
                        stacklevel=3,
                    )
            else:
                new, favoured = self._new_unit(x, x_env, failure)
                self.made_at_failure += [bool(failure)] if self.records_failures else []  # ϕ, ϕ_p
                self.robot.activate(new)
                self._alone(new)  # neighbor_smoothing: a new unit acts alone (w_u = 1)
                if self.exploration_bonus > 0.0:
                    self.itpm.arrays.visits[new, favoured] = 1.0  # the reflex's action, selected once
                # Q(u, a') = k_q (reflex_advice: Q⁺(x', a') = k_q + ω, a' being the reflex's action at x')
                if self._advised:
                    k_q, omega = self.initial_q, self.reflex_advice
                    return Perception(Pair(new, favoured, 0.0, 0.0), True, k_q + omega, b1, b2, new, omega)
                if self.reflex_as_action and self._reflex_leads(failure):  # (u, R), Q(u, R) = k_q (+ μ)
                    pair = Pair(new, self.reflex_column, 0.0, 0.0)
                    q_new = float(self.itpm.q_values[new, self.reflex_column])
                    return Perception(pair, True, q_new, b1, b2, new, reflex_choice=favoured)
                return Perception(Pair(new, favoured, 0.0, 0.0), True, self.initial_q, b1, b2, new)
        if self._advised:  # reflex_advice: step 5 on Q⁺(x', ·) = Q(i', ·) + Φ(x', ·)
            advised = self._select_advised(b1, x_env)
            return Perception(advised.pair, advised.greedy, advised.q_value, b1, b2, -1, advised.advice)
        if self.reflex_as_action:  # step 5 over the M actions and R (on Q̃(x', ·) with neighbor_smoothing)
            row = self._smoothed_row(b1, b2, x) if self._smoothing else None
            pair, greedy, q_value, choice = self._select_with_reflex(b1, x_env, q=row)
            return Perception(pair, greedy, q_value, b1, b2, -1, reflex_choice=choice)
        pair, greedy, q_value = self._select_smoothed(b1, b2, x) if self._smoothing else self._select(b1)
        return Perception(pair, greedy, q_value, b1, b2, -1)

    def _reflex_disagrees(self, nearest: int, distance: float, x_env: np.ndarray) -> bool:
        # reflex_refinement τ > 0 (beyond the paper): x' lies in the receptive field of its nearest unit b'
        # but farther than τ k_r from its centre, and the reflex's action at x' is not its action at the
        # centre: the map then gets a unit where the reflex's choice changes inside a field (section 2.2:
        # the ITPM "adjusts dynamically the necessary resolution"), as step 4 inserts one outside every field
        tau = self.reflex_refinement
        if tau <= 0.0 or self.reflex_index is None or nearest < 0:
            return False
        if not distance > tau * self.itpm.receptive_field:
            return False
        centre = self.itpm.positions[nearest]
        if self.observation_scale is not None:
            centre = centre * np.asarray(self.observation_scale)  # the reflex sees raw observations
        return self.reflex_index(x_env) != self.reflex_index(centre.astype(np.asarray(x_env).dtype))

    def _action_of(self, pair: Pair, reflex_choice: int = -1) -> float:
        # a, in the units of the actions: the section-3.2 blend, or the discrete action itself (R: the
        # reflex's action reflex_choice, reflex_as_action)
        if pair.best == self.reflex_column:
            return self.actions[reflex_choice]
        if self.continuous:
            return blended_action(self._actions_arr, pair.best, pair.right, pair.left)
        return self.actions[pair.best]

    def _commit(self, pair: Pair, greedy: bool, reflex_choice: int = -1) -> None:
        # step 8: b ← i', a ← a' (reflex_choice: the reflex's action when a' is R, reflex_as_action)
        robot = self.robot
        robot.pair, robot.greedy, robot.action_value = pair, greedy, self._action_of(pair, reflex_choice)
        robot.reflex_choice = reflex_choice

    # -------------------------------------------------------------- episodes
    def start(self, x: np.ndarray) -> None:
        """Step 1 (initialisation): classify the first situation of an episode and select its action."""
        x64 = self._map_input(x)  # one conversion: every map operation is then float64
        seen = self._perceive(x64, False, x)
        self.itpm.self_organize(x64, seen.nearest, seen.second, seen.new_unit)
        self._commit(seen.pair, seen.greedy, seen.reflex_choice)
        self.robot.advice = seen.advice  # Φ(x, a) (reflex_advice; else 0)
        if self.robot.replay is not None:
            self.robot.replay.begin(x64)
        self.robot.advance_blend()

    def end_episode(self) -> None:
        """Clear every trace (the robot is placed anew, section 4); the next call must be ``start``."""
        robot = self.robot
        if robot.active:
            self.itpm.clear_traces(robot.active_buf[: len(robot.active)])
        robot.set_active([])
        robot.pair, robot.reflex_choice = NO_PAIR, -1
        if robot.replay is not None:
            robot.replay.has_last = False

    def step(
        self, reward: float, x_next: np.ndarray, failure: bool = False, terminated: bool = False
    ) -> float:
        """
        Steps 2-8 of section 2.3 for one transition (x, a) → (z, x').

        :param reward: z.
        :param x_next: x', shape (D,) (the true last observation at a truncation).
        :param failure: x' is a failure state (a unit is then inserted from the reflex).
        :param terminated: x' is a true terminal state: target z (no bootstrap, no classification).
        :return: The TD error δ.
        """
        robot = self.robot
        pair, greedy = robot.pair, robot.greedy
        if pair.unit < 0:
            raise RuntimeError("TDLearner.step() called before start(): no current situation")
        if pair.unit not in robot.active_set:
            robot.activate(pair.unit)
        if self._smoothing:  # neighbor_smoothing: the pair's Q is read from these units too
            for unit in robot.blend_units():
                robot.activate(unit)
        n_decay = len(robot.active)  # the units whose traces decay: all but a unit inserted at x'
        common = self.continuous or self.exploration_rate == 0.0
        if not terminated and not failure and common and not self._python_path:
            xk = self._map_input(x_next)
            # the common case: x' needs no new unit, no failure, greedy selection. The same operations as
            # the general path below (bit-identical results) in one compiled call: the nearest two units,
            # rule 1D, selection at b', δ, traces, ΔQ, rule 2 (section 2.2) and the action a'
            if self._smoothing:
                done = self._step_inside_smoothed(pair, xk, n_decay, reward)
            else:
                done = self.itpm.step_inside(
                    self._td, pair, xk, robot.active_buf, n_decay, (reward, self.learning_rate, self.rho)
                )
            if done.status != STEP_NEEDS_GENERAL_PATH:
                # step 8 (a' is greedy unless the exploration bonus chose it)
                robot.pair, robot.greedy, robot.action_value = (
                    done.pair,
                    done.status != STEP_EXPLORED,
                    done.action,
                )
                if self._smoothing:
                    robot.advance_blend()
                delta = done.delta
            elif done.pair.unit < 0 and self.itpm.n_units:  # every distance is NaN/inf: so is x'
                raise NonFiniteObservationError(f"the observation contains NaN or inf: {x_next!r}")
            else:
                delta = self._general_step(reward, x_next, failure, terminated, n_decay)
        else:
            delta = self._general_step(reward, x_next, failure, terminated, n_decay)
        if self.average and greedy:
            # 6.3: Δρ = β (z − ρ + Q(i', a') − Q(i, a)) on greedy steps (a greedy), then β ← β / (1 + β)
            self.rho += self.beta * delta
            self.beta = self.beta / (1.0 + self.beta)
        robot.since_prune += 1
        if robot.since_prune >= PRUNE_EVERY:
            self._prune()  # traces and the active set only: the order among steps 7-8 does not matter
        if robot.replay is not None:  # replay_size > 0 (beyond the paper, Lin 1992; sb3_cq.learners.replay)
            x_stored = None if terminated else self._map_input(x_next)
            robot.replay.learn(
                (pair.best, pair.right, pair.left, reward), x_stored, self.rng, self.replay_updates,
                self.itpm, self._td, (self.learning_rate, self.rho),
            )  # fmt: skip
        return delta

    def _general_step(
        self, reward: float, x_next: np.ndarray, failure: bool, terminated: bool, n_decay: int
    ) -> float:
        # step() when x' needs a new unit, is a failure or terminal state, or the selection may explore:
        # steps 3-8 of section 2.3 one by one (step() then updates ρ and prunes the traces)
        itpm, robot = self.itpm, self.robot
        pair = robot.pair
        if terminated:
            seen = None
            q_next = 0.0
        else:
            x64 = self._map_input(x_next)
            seen = self._perceive(x64, failure, x_next)  # steps 3-5 (may insert u with e(u, a') = 1)
            q_next = seen.q_value
        # TD target: discounted z + γ Q(i', a') (3.1, 3.2); average reward z − ρ + Q(i', a') (3.3)
        target = reward - self.rho + q_next if self.average else reward + self.gamma * q_next
        if self._advised:  # reflex_advice: F = γ Φ(x', a') − Φ(x, a) (q_next is Q⁺(x', a') = Q + Φ)
            target -= robot.advice
        # δ = target − Q(i, a); 6.1 replacing traces (every trace × λγ, then the current pair's set);
        # 6.2 ΔQ = α δ e
        if robot.blend is not None:  # neighbor_smoothing: δ = target − Q̃(x, a), ΔQ(j, ϱ) in proportion to w_j
            delta = self._td_update_smoothed(n_decay, pair, target)
        else:
            delta = itpm.td_update(
                robot.active_buf, n_decay, len(robot.active), pair, self.td_rule, self.learning_rate, target
            )
            if self.fixed_action_sample_average and not robot.greedy and pair.best < self.n_actions:
                # an ε_f step (continuous mode's only non-greedy one): δ / N in place of α δ
                average_explored(
                    itpm.arrays.q, itpm.arrays.visits, pair.unit, pair.best, delta, self.learning_rate
                )
        if failure and self.reflex_yields_at_failures:  # reflex_as_action: a failure closes R's lead
            self._yield_reflex(n_decay)
        if seen is not None:
            itpm.self_organize(x64, seen.nearest, seen.second, seen.new_unit)  # step 7 (section 2.2)
            self._commit(seen.pair, seen.greedy, seen.reflex_choice)
            robot.advice = seen.advice
            robot.advance_blend()
        return float(delta)

    def _prune(self) -> None:
        robot = self.robot
        robot.since_prune = 0
        n = len(robot.active)
        if not n:
            return
        k = self.itpm.prune_traces(robot.active_buf, n, self.trace_cutoff)
        if k < n:  # the kept units are now the first k of the buffer, in their order
            robot.active = robot.active_buf[:k].tolist()
            robot.active_set = set(robot.active)
