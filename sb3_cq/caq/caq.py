"""ContinuousActionQ: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) as an SB3 algorithm."""

from __future__ import annotations

import warnings
from collections import deque
from collections.abc import Callable
from typing import Any, ClassVar, TypeVar, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule

from sb3_cq.caq.logs import LogsMixin
from sb3_cq.caq.persistence import ModelFileMixin
from sb3_cq.caq.policies import ITPMPolicy
from sb3_cq.caq.reflex_setup import resolve_reflex
from sb3_cq.caq.stepping import (
    StepInputError,
    action_reader,
    check_failure_flag,
    env_stepper,
    option_schedule_setters,
    schedule_setters,
)
from sb3_cq.common.validation import (
    action_values,
    blend_scale_at,
    check_hyperparameters,
    check_learn_observation,
    check_learning_rate,
    check_observation_scale,
    check_options,
    check_other_q_fraction,
    check_spaces,
    exploration_bonus_at,
    fixed_action_exploration_at,
    resolve_observation_scale,
)
from sb3_cq.learners.td import NonFiniteObservationError

__all__ = ["ContinuousActionQ"]

SelfContinuousActionQ = TypeVar("SelfContinuousActionQ", bound="ContinuousActionQ")


class ContinuousActionQ(ModelFileMixin, LogsMixin, BaseAlgorithm):
    """
    Continuous-action Q-learning with an incremental topology preserving map (Millán, Posenato & Dedieu,
    "Continuous-Action Q-Learning", Machine Learning 49, 2002).

    Units of an ITPM (section 2) partition the observation space; each holds the Q-values of M discrete
    actions. A unit is inserted from the env's built-in reflex whenever a situation lies outside the nearest
    receptive field or is a failure state (``info["failure"]``), with Q-values such that a greedy policy
    takes the reflex's action. Only the nearest unit acts: in continuous mode the action is the blend of
    the best discrete action with its two neighbours (section 3.2); in discrete mode ε-greedy (3.1). The
    Q-values learn by Sarsa(λ) (discounted reward, 3.1-3.2) or R-learning (average reward, 3.3) with
    replacing traces. The readings of the paper's ambiguous passages are in docs/algorithm.md.
    Defaults are the paper's Table 1.

    :param policy: The policy ("ITPMPolicy" or the class).
    :param env: The environment (a Gymnasium env, a VecEnv with one env, or a registered id).
    :param learning_rate: α, the TD learning rate (Table 1: 0.1); a float or an SB3 schedule of the
        remaining progress.
    :param receptive_field: k_r, the radius of every unit's receptive field (Table 1: 0.2).
    :param initial_q: k_q, the Q-value of the reflex's action in a new unit; the others are drawn from
        [0, k_q/2] (Table 1: 3.0).
    :param nearest_lr: δ, how fast the nearest unit moves toward the situation (Table 1: 0.05).
    :param neighbor_lr: δ_r, how fast its neighbours move (Table 1: 0.005).
    :param exploration_rate: ε of the discrete methods (Table 1: 0.0); not used in continuous mode.
    :param trace_decay: λ (Table 1: 0.7); traces decay by λγ.
    :param gamma: γ, the discount factor (Table 1: 0.95).
    :param average_reward_lr: β0, the initial rate of the average-reward estimate ρ (Table 1: 0.1).
    :param n_actions: M, the number of discrete actions (Table 1: 5). For a Box action space they are
        evenly spaced over its bounds; for Discrete(M) they are its M actions, in order.
    :param action_mode: "continuous" (section 3.2) or "discrete" (section 3.1).
    :param reward_mode: "discounted" (Sarsa(λ)) or "average" (R-learning, section 3.3).
    :param reflex: The built-in reflex, a callable observation -> env action; None takes the env's
        ``reflex`` attribute, or for an env without one the reflex ``sb3_cq.reflexes.gym_tasks`` ships for its
        Gymnasium id (Pendulum-v1, MountainCarContinuous-v0, LunarLanderContinuous-v3, CartPole-v1);
        "none" asks for unbiased initialisation (no reflex: a new unit's favoured
        action is drawn uniformly at random).
    :param observation_scale: The units in which ``receptive_field`` (and the map) measures observations.
        None (the paper): raw observation units. ``"bounds"``: each dimension divided by its range
        ``high - low`` in the observation space (all bounds must be finite), so that k_r means the same
        share of every dimension on any Box observation (e.g. on MountainCarContinuous-v0, whose velocity
        spans 0.14 and position 1.8, a raw k_r = 0.2 covers all velocities). A number or a sequence (one
        per dimension): divide by it. On WallFollowing (every bound [0, 1]) "bounds" changes nothing.
        A map that stays tiny (under 10 units after 1,000 steps) warns at the end of ``learn()``.
    :param other_q_fraction: f, where a new unit's other Q-values are drawn from: uniform in [0, f k_q]
        (section 2.1: [0, k_q/2], f = 1/2, the default). With the paper's k_q = 3 above what the task can
        pay (V ≤ 0.1 / (1 − γ) = 2 on WallFollowing), the reflex's action decays below the best of four
        draws from [0, 1.5] (expected 1.2) after a few visits even where it never fails, and the unit
        switches to a random action: most of the map's extra steering in the v1 world comes from there
        (``benchmarks/scripts/regime.py``). A small f keeps the reflex's action until TD errors (failures)
        push it below f k_q: TD then overturns only the reflex actions that do badly (f < 1 keeps the reflex's
        action greedy in a new unit).
    :param blend_scale: κ, beyond the paper: the section-3.2 blend weights become κ / (2 + d²), so that the
        continuous action moves at most κ/2 of a step from the best discrete action a_l (the paper: κ = 1, the
        default, bit for bit; 0 executes a_l, with one trace and one Q-value per step as in discrete mode).
        A float in [0, 1] or an SB3 schedule of the remaining progress (e.g. a linear decay from 1: the
        paper's exploration early, straighter actions later), evaluated at every step like ``learning_rate``.
        Why: the blend explores by up to half a step around a_l all the time, which on WallFollowing moves
        the executed steering out of the [−5°, +5°] band that earns the lane reward (an exploration cost the
        paper notes in section 4: the continuous method "steer[s] slightly over 1° more per step"). Only
        continuous mode reads it.
    :param reflex_refinement: τ in [0, 1), beyond the paper (0, the default, is the paper's map): a unit is
        also inserted from the reflex at x' when x' lies inside its nearest unit's receptive field but
        farther than τ k_r from the unit's centre, and the reflex's action at x' differs from its action at
        the centre. Why: in the paper's regime most units keep the reflex's action at their own centre,
        yet the deployed robot's action matches the reflex's in the situations it visits only about half
        the time, and is straight far less often than the reflex there
        (``benchmarks/results/learner/diagnose.md``): a unit made where the reflex turns covers situations
        where it goes straight. Section 2.2 gives the ITPM adaptive resolution through insertion; this
        inserts where the reflex's choice changes inside a field. Each step then calls the reflex twice
        more and takes the learner's Python path (``benchmarks/scripts/learner_options.py`` reports the
        cost).
    :param neighbor_smoothing: ς >= 0, beyond the paper (0, the default, is the paper's: only the
        nearest unit is read). Q at a situation x is read as Q̃(x, ϱ) = Σ_j w_j Q(j, ϱ) over the nearest
        unit b' and its ITPM neighbours, with normalised Gaussian weights w_j ∝ exp(−‖x − w_j‖² / (2σ²)),
        σ = ς times the distance from b' to its nearest neighbour (the widths of normalised RBF networks,
        Moody & Darken 1989), and each TD error is credited to every Q(j, ϱ) in proportion to w_j, as in
        fuzzy Q-learning (Glorennec & Jouffe 1997). Action selection (ε-greedy, or the section-3.2 blend
        with its best action l and the weights of l ± 1 computed from Q̃), the TD targets and errors of
        both reward modes and ``predict`` all use Q̃; a unit just inserted from the reflex acts alone.
        Why: most units keep the reflex's action at their centre, yet the deployed robot's action matches
        the reflex's only about half of the time in the situations it visits
        (``benchmarks/results/learner/diagnose.md``): one unit's Q-values hold for its whole receptive
        field, while Q̃ varies inside it. docs/algorithm.md, "Options beyond the paper".
    :param exploration_bonus: c >= 0, beyond the paper (0, the default, is the paper's selection bit for
        bit): step 5 selects the best discrete action l, and in continuous mode the section-3.2 blend weights,
        from the optimistic scores Q(i, ϱ) + c / √(1 + N(i, ϱ)) in place of Q(i, ϱ), where N(i, ϱ) counts how
        often ϱ was selected in unit i (the reflex's action once at the unit's creation). A count-based bonus
        (MBIE-EB's β / √n(s, a), Strehl & Littman 2008; UCB1's optimism under uncertainty, Auer et al. 2002)
        that decays per unit and action as the action is tried. It enters the selection only, not the TD
        target (Q(i', a') is the blend of Q itself) nor deployment (``predict`` is greedy in Q). Why: a new
        unit's other actions start at [0, f k_q], below the reflex's k_q, so TD only ever learns about the
        actions the reflex chose; the bonus makes the learner try each action until its Q-value has been
        measured. A float or an SB3 schedule of the remaining progress (a decay to 0 ends exploration),
        evaluated at every step like ``learning_rate``; the counts are kept while c > 0 and saved with the
        model. ``benchmarks/scripts/learner_options.py`` round 3 ablates it (not confirmed on held-out seeds:
        ``benchmarks/results/learner/confirm-3.md``).
    :param replay_size: K, beyond the paper (0, the default, with ``replay_updates`` 0: the paper's learner
        bit for bit): each robot (env) keeps its last K transitions (x, a, z, x', terminal) in a ring buffer,
        saved with the model. Why: the paper's learner uses each transition once (Lin 1992, "Self-improving
        reactive agents based on reinforcement learning, planning and teaching": experience replay).
    :param replay_updates: n, beyond the paper (0: off; > 0 needs ``replay_size`` > 0): after every real
        learning step, n transitions drawn uniformly from the robot's buffer (the learner's RNG) are
        replayed, each as a one-step update of Q at the unit nearest the stored x in the current map,
        toward z + γ Q(b', a*) (or z − ρ + Q(b', a*) with R-learning) with a* the greedy selection at the
        unit b' nearest x'. Replays move no unit, insert no unit, touch no edge, no eligibility trace, and
        neither ρ nor β (``sb3_cq.learners.replay``: what and why). Cost: at most 2n nearest-unit searches
        per step.
    :param reflex_advice: ω >= 0, beyond the paper (0, the default, is the paper's learner bit for bit):
        look-ahead advice (Wiewiora, Cottrell & Elkan 2003, "Principled methods for advising reinforcement
        learning agents"; potential-based shaping, Ng, Harada & Russell 1999) with the potential
        Φ(x, ϱ) = ω where ϱ is the reflex's action at the situation x itself, else 0. Step 5 selects
        (ε-greedy, or the section-3.2 blend) on Q(i, ϱ) + Φ(x, ϱ), and TD learns from the shaped error
        δ = z + F + γ Q(i', a') − Q(i, a) with F = γ Φ(x', a') − Φ(x, a) (R-learning: γ = 1), so that Q
        learns Q* − Φ and the advised greedy policy is the one TD alone would reach; ``predict`` selects on
        Q + Φ too. Why (``sb3_cq.learners.advice``): the advice reads the reflex where the robot is, and TD
        overrides it only where its Q-values have learnt a margin of ω. Needs a reflex; each step calls it
        once and takes the learner's Python path (``benchmarks/scripts/learner_options.py`` round 6).
    :param insert_at_failures: Beyond the paper when False (True, the default, is section 2.3's step 4): a
        failure state inserts a unit only outside every receptive field, as any state does (why, and its
        ablation: docs/algorithm.md, "Options beyond the paper").
    :param insert_at_exploratory_failures: Beyond the paper when False (True, the default, is step 4 for
        every step): a failure reached by a step that was not greedy in Q (ε_f, ε or the count bonus chose
        its action) inserts a unit only outside every receptive field; TD still learns from it. Why:
        rounds 24 and 30 measured exploration's cost as the units its failures make, which turn over their
        whole field (``benchmarks/scripts/learner_options.py`` round 31).
    :param failure_field: ϕ in (0, 1], beyond the paper (1, the default, is the paper's k_r for every unit):
        a unit made at a failure state has the receptive field ϕ k_r (``sb3_cq.learners.fields``: why).
    :param predict_failure_field: ϕ_p in (0, 1] or None (the default: ϕ), beyond the paper: that field in
        ``predict`` alone, learning keeping ϕ (``sb3_cq.learners.fields``: why).
    :param reflex_as_action: Beyond the paper when True (False, the default, is the paper's learner bit for
        bit): every unit gets an (M+1)-th action R, "act as the reflex acts in the situation x itself",
        whose Q-value TD learns as any action's; a new unit favours R (Q = k_q), the reflex's fixed action at
        its centre coming next (f k_q). Why (``sb3_cq.learners.reflex_column``): a unit's fixed action holds
        for its whole receptive field, while the reflex acts otherwise across it; with R, where the reflex
        acts is learnt unit by unit (a one-step option, Sutton, Precup & Singh 1999). Needs a reflex; each
        step calls it once and takes the learner's Python path (``benchmarks/scripts/learner_options.py``
        round 14).
    :param reflex_action_lead: μ > 0 or None (the default), with ``reflex_as_action`` only: a new unit's
        fixed actions get the paper's own row (the reflex's action at the centre k_q) and R gets k_q + μ, so
        that a unit follows the reflex until R has lost μ to TD, then acts as the paper's unit; None: R at
        k_q, the reflex's fixed action at f k_q (round 14's row). Why: with that row R keeps 99% of the
        units after 10,000 steps (``sb3_cq.learners.reflex_column``; round 15 ablates μ).
    :param reflex_lead_at_failures: With ``reflex_action_lead``: False gives a unit made at a failure state R
        at k_q − μ, so it starts as the paper's unit (the reflex's fixed action there); True (the default):
        R leads in every new unit. Why: the units made at failure states are what keeps the paper's learner
        safe (learner_options rounds 9-10, 13), and with R leading there the robot keeps the reflex's
        failures where the reflex fails often (round 18's furnished room); round 19 ablates it.
    :param reflex_yields_at_failures: With ``reflex_as_action``: True makes a failure close R's lead over each
        unit's best fixed action in proportion to the unit's trace on R, after the failure's TD update (the
        unit that acted last gives the reflex up at once); False (the default): R is given up only as TD
        lowers it. Why: units with few visits kept R through several failures where the reflex fails often
        (round 18's furnished room; ``sb3_cq.learners.reflex_column``); round 20 ablates it.
    :param fixed_action_exploration: ε_f in [0, 1], a number or an SB3 schedule of the remaining progress,
        with ``reflex_as_action`` in continuous mode only (0, the default: the paper's continuous selection,
        which never explores): the chance that a learning step takes one of the M fixed actions uniformly at
        random, executed exactly, in place of the greedy choice (section 3.1's ε-greedy over the fixed
        actions). Not used by ``predict``. Why: with R a unit's other fixed actions are never selected, so TD
        never values them, and the robot steered more than the reflex (``sb3_cq.learners.reflex_column``;
        learner_options round 24 ablates it).
    :param fixed_action_exploration_radius: r_f, an integer >= 1, or None (the default: ε_f draws among all M
        fixed actions): with ``fixed_action_exploration``, an exploratory step draws uniformly among the
        fixed actions at most r_f steps from the one the greedy choice would execute (the reflex's action
        where R leads, else the blend's best action l), that action itself excluded: noise around the
        executed action (issue 20), so that a correction next to the reflex's choice is tried and valued
        by TD without the far turns that made round 24's failures (learner_options round 30 ablates it).
    :param fixed_action_optimism: False (the default: an ε_f draw leaves Q as it is) or True, with
        ``fixed_action_exploration``: the first time ε_f draws a fixed action in a unit, its Q-value is raised
        to the unit's Q(i, R) if it is below (optimistic initial values relative to the unit's own: Sutton &
        Barto 2018, section 2.6; issue 20's "optimistic values for untried actions relative to the unit's
        own"). Greedy steps then take it (a tie goes to the fixed action) until TD has valued it below R, so
        it is tried on-policy as often as it takes to value it. Why: on Pendulum-v1 the tuned map's zero
        correction is valued up to 33-40 after 50,000 decisions while the other corrections' median stays
        at 0.66, near their start in [0, f k_q] (``learner_gym diagnose --round 40``), so ε_f's draws alone
        never make one a unit's choice (learner_gym round 38). Measured in round 40: with the lift R stays
        best in only 3-12 of 71-83 units and the return falls (−211.5 to −230.8 against −180.9), so it is
        not chosen. The draws are counted in ``itpm.visits``, saved with the model. Not combined with
        ``neighbor_smoothing``.
    :param fixed_action_sample_average: False (the default: every TD update moves Q by α δ e, the paper's
        6.2) or True, with ``fixed_action_exploration``: the TD update of an ε_f step from (i, a) moves
        Q(i, a) by δ / N(i, a), N the ε_f steps from a in unit i so far, while that is more than α: the
        sample-average rate for an action's first tries (Sutton & Barto 2018, section 2.4), the paper's α
        after. Why: with α = 0.019 a correction tried a dozen times in a unit stays near its start in
        [0, f k_q] (``learner_gym diagnose --round 40``); averaged, its first tries value it, and unlike
        ``fixed_action_optimism`` nothing is taken greedily before it has been tried (learner_gym round 44
        ablates it). N is counted in ``itpm.visits``, saved with the model. Not combined with
        ``neighbor_smoothing`` nor with ``fixed_action_optimism``.
    :param max_units: Cap on the number of units (None: unbounded, as in the paper). When it is reached no
        unit is inserted any more and the nearest unit is reused; a warning is issued once. Without a cap
        every observation outside all receptive fields (and every failure) inserts a unit, and a step's
        nearest-unit search is linear in the units: on inputs that never fall inside a receptive field the
        map gains a unit per step and steps/s falls as 1 / units (``benchmarks/scripts/growth.py``,
        docs/reliability.md). A cap bounds the cost of a step and the map's memory.
    :param policy_kwargs: Additional arguments for the policy.
    :param stats_window_size: Window of episodes for the rollout logging averages.
    :param tensorboard_log: The TensorBoard log folder (None: no TensorBoard).
    :param verbose: 0 nothing, 1 training information, 2 debug.
    :param seed: Seed of the learner's random generator (Q initialisation, ε-exploration) and the env.
    :param device: Kept for SB3's signature; everything runs in numpy on the CPU.
    :param _init_setup_model: Whether to build the policy at creation.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"ITPMPolicy": ITPMPolicy}
    policy: ITPMPolicy

    def __init__(
        self,
        policy: str | type[ITPMPolicy] = "ITPMPolicy",
        env: GymEnv | str | None = None,
        learning_rate: float | Schedule = 0.1,
        receptive_field: float = 0.2,
        initial_q: float = 3.0,
        nearest_lr: float = 0.05,
        neighbor_lr: float = 0.005,
        exploration_rate: float = 0.0,
        trace_decay: float = 0.7,
        gamma: float = 0.95,
        average_reward_lr: float = 0.1,
        n_actions: int = 5,
        action_mode: str = "continuous",
        reward_mode: str = "discounted",
        reflex: Any = None,
        observation_scale: str | float | list[float] | None = None,
        other_q_fraction: float = 0.5,
        blend_scale: float | Schedule = 1.0,
        reflex_refinement: float = 0.0,
        neighbor_smoothing: float = 0.0,
        exploration_bonus: float | Schedule = 0.0,
        replay_size: int = 0,
        replay_updates: int = 0,
        reflex_advice: float = 0.0,
        insert_at_failures: bool = True,
        insert_at_exploratory_failures: bool = True,
        failure_field: float = 1.0,
        predict_failure_field: float | None = None,
        max_units: int | None = None,
        reflex_as_action: bool = False,
        reflex_action_lead: float | None = None,
        reflex_lead_at_failures: bool = True,
        reflex_yields_at_failures: bool = False,
        fixed_action_exploration: float | Schedule = 0.0,
        fixed_action_exploration_radius: int | None = None,
        fixed_action_optimism: bool = False,
        fixed_action_sample_average: bool = False,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        check_hyperparameters(locals())  # every argument of HYPERPARAMETERS, by name
        check_observation_scale(observation_scale)
        check_other_q_fraction(other_q_fraction)
        blend_scale_at(blend_scale, 1.0)
        check_options(locals())  # the options beyond the paper, alone and together
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            support_multi_env=True,
            seed=seed,
        )
        self.receptive_field = float(receptive_field)
        self.initial_q = float(initial_q)
        self.nearest_lr = float(nearest_lr)
        self.neighbor_lr = float(neighbor_lr)
        self.exploration_rate = float(exploration_rate)
        self.trace_decay = float(trace_decay)
        self.gamma = float(gamma)
        self.average_reward_lr = float(average_reward_lr)
        self.n_actions = int(n_actions)
        self.action_mode = action_mode
        self.reward_mode = reward_mode
        self.max_units = max_units
        self.observation_scale = observation_scale
        self.other_q_fraction = float(other_q_fraction)
        self.blend_scale = blend_scale
        self.reflex_refinement = float(reflex_refinement)
        self.neighbor_smoothing = float(neighbor_smoothing)
        self.exploration_bonus = exploration_bonus
        self.replay_size = int(replay_size)
        self.replay_updates = int(replay_updates)
        self.reflex_advice = float(reflex_advice)
        self.insert_at_failures = insert_at_failures
        self.insert_at_exploratory_failures = insert_at_exploratory_failures
        self.failure_field = float(failure_field)
        self.predict_failure_field = None if predict_failure_field is None else float(predict_failure_field)
        self.reflex_as_action = bool(reflex_as_action)
        self.reflex_action_lead = None if reflex_action_lead is None else float(reflex_action_lead)
        self.reflex_lead_at_failures = reflex_lead_at_failures
        self.reflex_yields_at_failures = reflex_yields_at_failures
        self.fixed_action_exploration = fixed_action_exploration
        self.fixed_action_exploration_radius = fixed_action_exploration_radius
        self.fixed_action_optimism = bool(fixed_action_optimism)
        self.fixed_action_sample_average = bool(fixed_action_sample_average)
        self.reflex = reflex
        self._n_units_at_dump = 0
        self._td_abs_sum = 0.0
        self._td_count = 0
        self._ep_metric_buffers: dict[str, deque] = {}
        self._tiny_map_warned = False
        # load() builds the model with default arguments and _init_setup_model=False, then restores the
        # saved attributes (SB3 checks the spaces itself): the env-fit checks are for a new model only
        if self.env is not None and _init_setup_model:
            self._check_env_fits(reflex)
        if _init_setup_model:
            self._setup_model()

    def _get_policy_from_name(self, policy_name: str) -> type[BasePolicy]:
        # SB3's message ("Policy MlpPolicy unknown") does not say which names exist
        if policy_name not in self.policy_aliases:
            raise ValueError(
                f"Policy {policy_name} unknown: ContinuousActionQ's policy is the paper's map, "
                f"{' or '.join(repr(name) for name in self.policy_aliases)} (MlpPolicy and the other "
                "neural-network policies belong to SB3's gradient algorithms)"
            )
        return super()._get_policy_from_name(policy_name)

    def _check_env_fits(self, reflex: Any) -> None:
        check_spaces(self.observation_space, self.action_space, self.action_mode, self.n_actions)
        if self.action_mode == "continuous" and self.exploration_rate > 0.0:
            warnings.warn(
                f"exploration_rate={self.exploration_rate} is ignored in action_mode='continuous': ε is the "
                "exploration rate of the discrete methods (Table 1); the continuous blend explores by itself",
                UserWarning,
                stacklevel=3,
            )
        assert self.env is not None
        self.reflex = resolve_reflex(self.env, reflex, self.n_actions)

    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.set_random_seed(self.seed)
        actions = action_values(self.action_space, self.n_actions)
        learner_kwargs = {
            "action_mode": self.action_mode,
            "reward_mode": self.reward_mode,
            "learning_rate": check_learning_rate(self.lr_schedule, 1.0),  # α (learn() sets it every step)
            "receptive_field": self.receptive_field,  # k_r
            "initial_q": self.initial_q,  # k_q
            "nearest_lr": self.nearest_lr,  # δ
            "neighbor_lr": self.neighbor_lr,  # δ_r
            "exploration_rate": self.exploration_rate,  # ε
            "trace_decay": self.trace_decay,  # λ
            "gamma": self.gamma,  # γ
            "average_reward_lr": self.average_reward_lr,  # β0
            "max_units": self.max_units,
            "seed": self.seed,
            "other_q_fraction": self.other_q_fraction,  # f (section 2.1: 1/2)
            "blend_scale": blend_scale_at(self.blend_scale, self._current_progress_remaining),  # κ (3.2: 1)
            "reflex_refinement": self.reflex_refinement,  # τ (the paper: 0)
            "neighbor_smoothing": self.neighbor_smoothing,  # ς (the paper: 0, the nearest unit alone)
            "exploration_bonus": exploration_bonus_at(  # c (the paper: 0)
                self.exploration_bonus, self._current_progress_remaining
            ),
            "replay_size": self.replay_size,  # K (the paper: 0)
            "replay_updates": self.replay_updates,  # n (the paper: 0)
            "reflex_advice": self.reflex_advice,  # ω (the paper: 0)
            "insert_at_failures": self.insert_at_failures,  # step 4 at failure states (the paper: True)
            "insert_at_exploratory_failures": self.insert_at_exploratory_failures,  # after a non-greedy a too
            "failure_field": self.failure_field,  # ϕ (the paper: 1)
            "predict_failure_field": self.predict_failure_field,  # ϕ_p (None: ϕ)
            "reflex_as_action": self.reflex_as_action,  # R, the reflex as an action (the paper: False)
            "reflex_action_lead": self.reflex_action_lead,  # μ, R's lead over the paper's row (None: k_q)
            "reflex_lead_at_failures": self.reflex_lead_at_failures,  # False: failure units start without it
            "reflex_yields_at_failures": self.reflex_yields_at_failures,  # True: a failure closes R's lead
            "fixed_action_exploration": fixed_action_exploration_at(  # ε_f (the paper: 0)
                self.fixed_action_exploration, self._current_progress_remaining
            ),
            "fixed_action_exploration_radius": self.fixed_action_exploration_radius,  # r_f (None: all M)
            "fixed_action_optimism": self.fixed_action_optimism,  # an ε_f draw's first lift to Q(i, R)
            "fixed_action_sample_average": self.fixed_action_sample_average,  # ε_f steps' rate δ / N
            "observation_scale": resolve_observation_scale(self.observation_scale, self.observation_space),
        }
        self.policy = self.policy_class(  # type: ignore[assignment]
            self.observation_space,
            self.action_space,
            self.lr_schedule,
            actions=actions,
            learner_kwargs=learner_kwargs,
            **self.policy_kwargs,
        )
        self.policy = self.policy.to(self.device)
        self.policy.set_reflex(self.reflex)
        if self.env is not None:
            self.policy.learner.set_n_robots(self.n_envs)  # one current pair and trace set per robot

    # ------------------------------------------------------------------ learn
    def _transition(self, k: int, reward: float, x: np.ndarray, done: bool, info: dict[str, Any]) -> float:
        # one transition of section 2.3 for robot k (the learner's current robot), steps 2-8; at an episode
        # end, bootstrap from the true last observation on a truncation (a time limit is not a terminal
        # state), clear the traces and classify the reset observation (step 1)
        learner, obs_space = self.policy.learner, self.observation_space
        failure = info.get("failure", False)
        if type(failure) is not bool:
            failure = check_failure_flag(failure, k, self.num_timesteps)
        if not done:
            if x.shape != obs_space.shape:
                check_learn_observation(x, obs_space, "step")  # type: ignore[arg-type]
            try:
                return learner.step(reward, x, failure)
            except NonFiniteObservationError:  # the learner found NaN/inf before changing anything
                check_learn_observation(x, obs_space, "step")  # type: ignore[arg-type]
                raise
        terminal = info.get("terminal_observation")
        if info.get("TimeLimit.truncated", False) and terminal is not None:
            check_learn_observation(terminal, obs_space, "terminal")  # type: ignore[arg-type]
            delta = learner.step(reward, terminal, failure)
        else:  # terminated: the learner does not read x' (here possibly None), the target is z alone
            delta = learner.step(reward, cast(np.ndarray, terminal), failure, terminated=True)
        learner.end_episode()
        check_learn_observation(x, obs_space, "reset")  # type: ignore[arg-type]
        learner.start(x)
        return delta

    def _start_robots(self, fresh: bool) -> None:
        # step 1 of section 2.3 for every robot whose env was just reset or that has no current situation
        learner = self.policy.learner
        assert self._last_obs is not None and isinstance(self._last_obs, np.ndarray)
        for k in range(learner.n_robots):
            learner.use_robot(k)
            if fresh or learner.unit < 0:
                check_learn_observation(self._last_obs[k], self.observation_space, "reset")  # type: ignore[arg-type]
                learner.end_episode()
                learner.start(self._last_obs[k])

    def _collect_step(
        self,
        callback: BaseCallback,
        env_step: Any,
        read_actions: Any,
        schedules: list[Callable[[float], None]],
    ) -> tuple[bool, list[dict[str, Any]]]:
        """One step of every robot (steps 2-8 of section 2.3), in the shape of SB3's ``collect_rollouts``.

        ``schedules`` set the hyperparameters that follow a schedule (``stepping.schedule_setters``),
        ``read_actions`` gives the robots' actions (``stepping.action_reader``), ``env_step`` steps the
        VecEnv with them (``stepping.env_stepper``), ``_learn_transitions`` learns the transitions. Every
        reward is checked before any transition is learnt (a non-finite one, or one whose float32 value
        overflows, raises a ValueError and changes nothing). The callbacks' ``locals`` are this step's, named
        as SB3's ``OffPolicyAlgorithm.collect_rollouts`` names them: ``self``, ``actions``, ``new_obs``,
        ``rewards``, ``dones``, ``infos`` (not a copy of the whole frame).

        :return: (continue training, the last infos of the envs whose episode ended)
        """
        for set_at in schedules:  # α, κ, c from their schedules of the remaining progress
            set_at(self._current_progress_remaining)
        actions = read_actions()
        try:
            new_obs, rewards, dones, infos = env_step(actions)  # rewards checked, float32
        except StepInputError as error:
            raise ValueError(f"learn(), env step {self.num_timesteps + len(actions)}: {error}") from None
        self.num_timesteps += len(infos)
        ended = dones.tolist()
        self._learn_transitions(new_obs, rewards.tolist(), ended, infos)
        self._last_obs = new_obs
        self._last_episode_starts = dones
        callback.update_locals(
            {
                "self": self,
                "actions": actions,
                "new_obs": new_obs,
                "rewards": rewards,
                "dones": dones,
                "infos": infos,
            }
        )
        if not callback.on_step():
            return False, []
        self._update_current_progress_remaining(self.num_timesteps, self._total_timesteps)
        if True not in ended:  # SB3's Monitor writes info["episode"] at an episode's last step only
            return True, []
        self._update_info_buffer(infos, dones)
        return True, [info for info, done in zip(infos, ended, strict=True) if done]

    def _learn_transitions(
        self, new_obs: np.ndarray, rewards: list[float], ended: list[bool], infos: list[dict[str, Any]]
    ) -> None:
        # the transitions of one vector step, learnt **in env order 0, 1, ..., n-1**: env k's TD update,
        # unit insertion and self-organisation see the map as envs 0..k-1 left it in this step, so a run is
        # deterministic for a given seed and n_envs (the paper's single robot is n_envs=1)
        learner, obs_shape = self.policy.learner, self.observation_space.shape
        several = len(ended) > 1
        td_abs = 0.0
        for k, reward in enumerate(rewards):
            if several:
                learner.use_robot(k)
            x, info = new_obs[k], infos[k]
            failure = info.get("failure", False)
            if not ended[k] and type(failure) is bool and x.shape == obs_shape:  # _transition's common case
                try:
                    delta = learner.step(reward, x, failure)
                except NonFiniteObservationError:  # the learner found NaN/inf before changing anything
                    check_learn_observation(x, self.observation_space, "step")  # type: ignore[arg-type]
                    raise
            else:
                delta = self._transition(k, reward, x, ended[k], info)
            td_abs += abs(delta)
        self._td_abs_sum += td_abs
        self._td_count += len(ended)

    def learn(
        self: SelfContinuousActionQ,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "CAQ",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfContinuousActionQ:
        """
        Learn on-line for ``total_timesteps`` env steps (the paper's section 2.3 loop, one step at a time).

        With several envs (a VecEnv of n_envs > 1) the robots learn into one map: one map (positions,
        Q-values, edges), one ρ and β, one RNG; each env has its own current pair and its own eligibility
        traces, and inserts units where it needs them (``_collect_step``: the order). ``num_timesteps``
        counts env steps (n per vector step). A rollout, for the callbacks, lasts until an episode ends.

        :param total_timesteps: Number of env steps.
        :param callback: Callback(s) called at every step (``on_step`` returning False stops learning).
        :param log_interval: Log every ``log_interval`` episodes (and once at the end of learning).
        :param tb_log_name: Name of the TensorBoard run.
        :param reset_num_timesteps: Whether to reset the step counter (and the env).
        :param progress_bar: Show a progress bar (tqdm, rich).
        :return: The trained model.
        """
        if self.env is None:
            raise ValueError("this model has no env: pass one with model.set_env(env) before learn()")
        learner = self.policy.learner
        if learner.n_robots != self.env.num_envs:
            learner.set_n_robots(self.env.num_envs)
        obs_before = self._last_obs
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        self._start_robots(fresh=self._last_obs is not obs_before)
        # α; a schedule is checked every time it is evaluated (a finite value in (0, 1])
        learner.learning_rate = check_learning_rate(self.lr_schedule, self._current_progress_remaining)
        env_step = env_stepper(self.env, cast(spaces.Box, self.observation_space))  # check_spaces: a 1-D Box
        read_actions = action_reader(learner.robots, self.action_space, learner.reflex_column)
        schedules = schedule_setters(self)
        dumped_at = self.num_timesteps  # the env steps at the last dump_logs()
        callback.on_training_start(locals(), globals())
        continue_training = True
        while continue_training and self.num_timesteps < total_timesteps:
            callback.on_rollout_start()
            ended: list[dict[str, Any]] = []
            while not ended and self.num_timesteps < total_timesteps:
                continue_training, ended = self._collect_step(callback, env_step, read_actions, schedules)
                if not continue_training:
                    break
            callback.on_rollout_end()
            if continue_training and self._end_episodes(ended, log_interval):
                dumped_at = self.num_timesteps
        if log_interval is not None and log_interval > 0 and self.num_timesteps > dumped_at:
            self.dump_logs()
        callback.on_training_end()
        # κ, c and ε_f where learning stopped, as a model loaded from a file of it has them
        for set_at in option_schedule_setters(self):
            set_at(self._current_progress_remaining)
        learner.use_robot(0)
        self._warn_if_tiny_map()
        return self
