"""ContinuousActionQ: continuous-action Q-learning (Millán, Posenato & Dedieu, 2002) as an SB3 algorithm."""

from __future__ import annotations

import io
import json
import pathlib
import random
import sys
import time
import warnings
from collections import deque
from collections.abc import Iterable
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import recursive_getattr
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import get_system_info, safe_mean
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_cq.caq.policies import ITPMPolicy
from sb3_cq.learners import MAX_ROBOTS, NonFiniteObservationError
from sb3_cq.serialization import (
    CorruptModelFileError,
    ModelFileError,
    WrongFormatError,
    check_spaces_match,
    read_model_file,
    write_model_file,
)
from sb3_cq.validation import (
    NO_REFLEX,
    action_values,
    check_hyperparameters,
    check_learn_observation,
    check_learning_rate,
    check_observation_scale,
    check_other_q_fraction,
    check_reflex,
    check_spaces,
    resolve_observation_scale,
)

__all__ = ["ContinuousActionQ"]

TINY_MAP_STEPS = 1_000  # [steps] a map still under TINY_MAP_UNITS units after this many warns
TINY_MAP_UNITS = 10
SelfContinuousActionQ = TypeVar("SelfContinuousActionQ", bound="ContinuousActionQ")


def _is_int(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def _describe(value: Any) -> str:
    """A short, one-line description of a value from a file, for error messages."""
    if isinstance(value, np.ndarray):
        finite = bool(np.isfinite(value).all()) if value.dtype.kind in "fc" else True
        return f"a {value.dtype} array of shape {value.shape}{'' if finite else ' holding NaN or inf'}"
    text = repr(value).replace("\n", " ")
    return text if len(text) <= 100 else text[:97] + "..."


def _is_finite(value: Any) -> bool:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        return False
    try:
        return bool(np.isfinite(float(value)))
    except OverflowError:
        return False


# episode metrics read from the last info of an episode (Monitor's info keywords or the env's running
# totals, docs/architecture.md) -> logger key
EPISODE_METRICS = {
    "failures": "rollout/ep_failures_mean",
    "steer_total_deg": "rollout/ep_steer_mean",
    "collisions": "rollout/ep_collisions_mean",
}


class ContinuousActionQ(BaseAlgorithm):
    """
    Continuous-action Q-learning with an incremental topology preserving map (Millán, Posenato & Dedieu,
    "Continuous-Action Q-Learning", Machine Learning 49, 2002).

    Units of an ITPM (section 2) partition the observation space; each holds the Q-values of M discrete
    actions. A unit is inserted from the env's built-in reflex whenever a situation lies outside the nearest
    receptive field or is a failure state (``info["failure"]``), with Q-values such that a greedy policy
    takes the reflex's action. Only the nearest unit acts: in continuous mode the action is the blend of
    the best discrete action with its two neighbours (section 3.2); in discrete mode ε-greedy (3.1). The
    Q-values learn by Sarsa(λ) (discounted reward, 3.1-3.2) or R-learning (average reward, 3.3) with
    replacing traces. The readings of the paper's ambiguous passages are in ``sb3_cq.learners``.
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
        ``reflex`` attribute, or for an env without one the reflex ``sb3_cq.reflexes`` ships for its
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
        (``benchmarks/regime.py``). A small f keeps the reflex's action until TD errors (failures) push
        it below f k_q: TD then overturns only the reflex actions that do badly (f < 1 keeps the reflex's
        action greedy in a new unit).
    :param max_units: Cap on the number of units (None: unbounded, as in the paper). When it is reached no
        unit is inserted any more and the nearest unit is reused; a warning is issued once.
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
        max_units: int | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        check_hyperparameters(
            learning_rate=learning_rate,
            receptive_field=receptive_field,
            initial_q=initial_q,
            nearest_lr=nearest_lr,
            neighbor_lr=neighbor_lr,
            exploration_rate=exploration_rate,
            trace_decay=trace_decay,
            gamma=gamma,
            average_reward_lr=average_reward_lr,
            n_actions=n_actions,
            action_mode=action_mode,
            reward_mode=reward_mode,
            reflex=reflex,
            max_units=max_units,
        )
        check_observation_scale(observation_scale)
        check_other_q_fraction(other_q_fraction)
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
        self.reflex = self._resolve_reflex(reflex)

    def _resolve_reflex(self, reflex: Any) -> Any:
        assert self.env is not None
        if reflex is None:
            try:
                reflex = self.env.get_attr("reflex")[0]
            except AttributeError:
                reflex = self._shipped_reflex()
            if not callable(reflex):
                raise ValueError(f"the env's `reflex` attribute is not callable: {reflex!r}")
        if reflex != NO_REFLEX:
            check_reflex(
                reflex,
                self.observation_space,  # type: ignore[arg-type]
                self.action_space,
                action_values(self.action_space, self.n_actions),
            )
        return reflex

    def _shipped_reflex(self) -> Any:
        # an env without a `reflex` attribute: the crude reflex sb3_cq ships for its Gymnasium id, if any
        from sb3_cq.reflexes import REFLEXES

        assert self.env is not None
        try:
            spec = self.env.get_attr("spec")[0]
        except AttributeError:
            spec = None
        env_id = getattr(spec, "id", None)
        if env_id in REFLEXES:
            return REFLEXES[env_id]()
        raise ValueError(
            f"the env ({env_id or 'no registered id'}) has no `reflex` attribute and sb3_cq ships no reflex "
            f"for it (it has reflexes for {sorted(REFLEXES)}): pass reflex=<callable observation -> "
            "action>, or reflex='none' to ask for unbiased initialisation (no built-in reflex)"
        )

    def _setup_model(self) -> None:
        self._setup_lr_schedule()
        self.set_random_seed(self.seed)
        actions = action_values(self.action_space, self.n_actions)
        learner_kwargs = {
            "action_mode": self.action_mode,
            "reward_mode": self.reward_mode,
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
            self.policy.learner.set_n_slots(self.n_envs)  # one current pair and trace set per robot

    # ------------------------------------------------------------------ learn
    def _record_episode(self, info: dict[str, Any]) -> None:
        episode = info.get("episode") or {}
        for key in EPISODE_METRICS:
            value = episode.get(key, info.get(key))
            if value is not None:
                buffer = self._ep_metric_buffers.setdefault(key, deque(maxlen=self._stats_window_size))
                buffer.append(float(value))

    def _learn_step(
        self, learner: Any, reward: float, x: np.ndarray, done: bool, info: dict[str, Any]
    ) -> float:
        # one transition of section 2.3; at an episode end, bootstrap from the true last observation on a
        # truncation (a time limit is not a terminal state), clear the traces and classify the reset obs
        obs_space = self.observation_space
        failure = bool(info.get("failure", False))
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
        else:
            delta = learner.step(reward, terminal, failure, terminated=True)
        learner.end_episode()
        check_learn_observation(x, obs_space, "reset")  # type: ignore[arg-type]
        learner.start(x)
        return delta

    def learn(  # noqa: C901  (the per-step loop is kept inline: it runs 20,000+ times a second)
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
        if self.env.num_envs != 1:
            return self._learn_many(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps,
                                    progress_bar)  # fmt: skip
        obs_before = self._last_obs
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        env = self.env
        learner = self.policy.learner
        obs_space = self.observation_space
        assert self._last_obs is not None and isinstance(self._last_obs, np.ndarray)
        if self._last_obs is not obs_before or learner.unit < 0:
            # a fresh episode (the env was reset): step 1 of section 2.3
            check_learn_observation(self._last_obs[0], obs_space, "reset")  # type: ignore[arg-type]
            learner.end_episode()
            learner.start(self._last_obs[0])
        # A bare DummyVecEnv of one env is stepped directly, with DummyVecEnv.step_wait's semantics
        # (TimeLimit.truncated, terminal_observation, auto-reset) but without its deepcopy of the infos,
        # the largest per-step cost of the VecEnv layer; any VecEnv wrapper takes the generic path.
        env0 = env.envs[0] if type(env) is DummyVecEnv else None
        obs_dtype = obs_space.dtype
        callback.on_training_start(locals(), globals())
        callback.on_rollout_start()
        in_rollout = True
        steps_since_dump = 0
        constant_lr = not callable(self.learning_rate)
        lr_schedule = self.lr_schedule
        # α; a schedule is checked every time it is evaluated (a finite value in (0, 1])
        learner.learning_rate = check_learning_rate(lr_schedule, self._current_progress_remaining)
        ep_info_buffer, ep_success_buffer = self.ep_info_buffer, self.ep_success_buffer
        assert ep_info_buffer is not None and ep_success_buffer is not None
        discrete_actions = isinstance(self.action_space, spaces.Discrete)
        action_start = int(self.action_space.start) if discrete_actions else 0  # type: ignore[attr-defined]
        action_dtype = self.action_space.dtype
        obs_shape = obs_space.shape
        learner_step = learner.step
        while self.num_timesteps < total_timesteps:
            # the action a of the current pair, in the env's action space
            if discrete_actions:
                actions = np.array([learner.action_index + action_start])
            else:
                actions = np.array([[learner.action_value]], dtype=action_dtype)
            if env0 is None:
                new_obs, rewards, dones, infos = env.step(actions)
                rewards = np.asarray(rewards, dtype=np.float32)  # as DummyVecEnv stores them (_learn_many)
            else:  # DummyVecEnv.step_wait's semantics on its single env, without the deepcopy
                obs, reward, terminated, truncated, info = env0.step(actions[0])
                done = terminated or truncated
                info["TimeLimit.truncated"] = truncated and not terminated
                if done:
                    info["terminal_observation"] = obs
                    obs, env.reset_infos[0] = env0.reset()  # type: ignore[attr-defined]
                new_obs = np.array(obs, dtype=obs_dtype)[None]
                rewards = np.array([reward], dtype=np.float32)
                dones = np.array([done])
                infos = [info]
            self.num_timesteps += 1
            steps_since_dump += 1
            info = infos[0]
            if not constant_lr:
                learner.learning_rate = check_learning_rate(
                    lr_schedule, self._current_progress_remaining
                )  # α
            done = bool(dones[0])
            x = new_obs[0]
            if not done and x.shape == obs_shape:  # the common case of _learn_step
                try:
                    delta = learner_step(float(rewards[0]), x, bool(info.get("failure", False)))
                except NonFiniteObservationError:  # the learner found NaN/inf before changing anything
                    check_learn_observation(x, obs_space, "step")  # type: ignore[arg-type]
                    raise
            else:
                delta = self._learn_step(learner, float(rewards[0]), x, done, info)
            self._td_abs_sum += abs(delta)
            self._td_count += 1
            self._last_obs = new_obs
            self._last_episode_starts = dones
            callback.update_locals(locals())
            if not callback.on_step():
                break
            # BaseAlgorithm._update_info_buffer and _update_current_progress_remaining, for one env
            maybe_ep_info = info.get("episode")
            if maybe_ep_info is not None:
                ep_info_buffer.append(maybe_ep_info)
            if done and info.get("is_success") is not None:
                ep_success_buffer.append(info["is_success"])
            self._current_progress_remaining = 1.0 - float(self.num_timesteps) / float(self._total_timesteps)
            if dones[0]:
                self._episode_num += 1
                self._record_episode(info)
                callback.on_rollout_end()
                in_rollout = False
                if log_interval is not None and log_interval > 0 and self._episode_num % log_interval == 0:
                    self.dump_logs()
                    steps_since_dump = 0
                if self.num_timesteps < total_timesteps:
                    callback.on_rollout_start()
                    in_rollout = True
        if in_rollout:
            callback.on_rollout_end()
        if steps_since_dump and log_interval is not None and log_interval > 0:
            self.dump_logs()
        callback.on_training_end()
        self._warn_if_tiny_map()
        return self

    def _learn_many(
        self: SelfContinuousActionQ,
        total_timesteps: int,
        callback: MaybeCallback,
        log_interval: int,
        tb_log_name: str,
        reset_num_timesteps: bool,
        progress_bar: bool,
    ) -> SelfContinuousActionQ:
        """``learn`` with several robots (a VecEnv of n_envs > 1) learning into one map.

        One map (positions, Q-values, edges), one ρ and β, one RNG; each env k has its own current pair
        (unit, action, blend weights) and its own eligibility traces, and inserts units where it needs
        them. Order: at each vector step the actions of envs 0..n-1 are read from the map, the VecEnv
        steps them all, then the transitions are applied **in env order 0, 1, ..., n-1**: env k's TD
        update, unit insertion and self-organisation see the map as envs 0..k-1 left it in this step.
        So a run is deterministic for a given seed and n_envs (the paper's single robot is n_envs=1,
        the loop of :meth:`learn`). ``num_timesteps`` counts env steps (n per vector step).
        """
        assert self.env is not None
        env, n = self.env, self.env.num_envs
        learner = self.policy.learner
        if learner.n_slots != n:
            learner.set_n_slots(n)
        obs_before = self._last_obs
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        obs_space = self.observation_space
        assert self._last_obs is not None and isinstance(self._last_obs, np.ndarray)
        fresh = self._last_obs is not obs_before
        for k in range(n):
            learner.use_slot(k)
            if fresh or learner.unit < 0:  # step 1 of section 2.3 for robot k
                check_learn_observation(self._last_obs[k], obs_space, "reset")  # type: ignore[arg-type]
                learner.end_episode()
                learner.start(self._last_obs[k])
        callback.on_training_start(locals(), globals())
        callback.on_rollout_start()
        discrete_actions = isinstance(self.action_space, spaces.Discrete)
        action_start = int(self.action_space.start) if discrete_actions else 0  # type: ignore[attr-defined]
        episodes_since_dump = 0
        while self.num_timesteps < total_timesteps:
            learner.learning_rate = self.lr_schedule(self._current_progress_remaining)  # α
            chosen = []
            for k in range(n):
                learner.use_slot(k)
                index, value = learner.action_index, learner.action_value
                chosen.append(index + action_start if discrete_actions else value)
            if discrete_actions:
                actions = np.array(chosen)
            else:
                actions = np.array(chosen, dtype=self.action_space.dtype).reshape(n, 1)
            new_obs, rewards, dones, infos = env.step(actions)
            # float32, as DummyVecEnv stores rewards (SubprocVecEnv stacks them as float64): the same run
            # whichever VecEnv steps the envs
            rewards = np.asarray(rewards, dtype=np.float32)
            self.num_timesteps += n
            for k in range(n):
                learner.use_slot(k)
                delta = self._learn_step(learner, float(rewards[k]), new_obs[k], bool(dones[k]), infos[k])
                self._td_abs_sum += abs(delta)
                self._td_count += 1
            self._last_obs = new_obs
            self._last_episode_starts = dones
            callback.update_locals(locals())
            if not callback.on_step():
                break
            self._update_info_buffer(infos, dones)
            self._update_current_progress_remaining(self.num_timesteps, self._total_timesteps)
            for k in np.flatnonzero(dones).tolist():
                self._episode_num += 1
                episodes_since_dump += 1
                self._record_episode(infos[k])
                if log_interval is not None and log_interval > 0 and self._episode_num % log_interval == 0:
                    self.dump_logs()
                    episodes_since_dump = 0
        callback.on_rollout_end()
        if log_interval is not None and log_interval > 0 and episodes_since_dump:
            self.dump_logs()
        callback.on_training_end()
        learner.use_slot(0)
        self._warn_if_tiny_map()
        return self

    def _warn_if_tiny_map(self) -> None:
        n_units = self.policy.itpm.n_units
        if self.num_timesteps >= TINY_MAP_STEPS and n_units < TINY_MAP_UNITS and not self._tiny_map_warned:
            self._tiny_map_warned = True
            warnings.warn(
                f"the map has only {n_units} units after {self.num_timesteps} steps: with receptive_field="
                f"{self.receptive_field} nearly every situation falls into the same few receptive fields, so "
                "the map cannot tell situations apart. Measure it in comparable units "
                "(observation_scale='bounds') or use a smaller receptive_field",
                UserWarning,
                stacklevel=3,
            )

    def dump_logs(self) -> None:
        """Write the logs: episode statistics, the map's size, the TD error, ρ, α and the speed."""
        time_elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / time_elapsed)
        itpm = self.policy.itpm
        self.logger.record("time/episodes", self._episode_num, exclude="tensorboard")
        if self.ep_info_buffer:
            self.logger.record("rollout/ep_rew_mean", safe_mean([ep["r"] for ep in self.ep_info_buffer]))
            self.logger.record("rollout/ep_len_mean", safe_mean([ep["l"] for ep in self.ep_info_buffer]))
        for key, name in EPISODE_METRICS.items():
            if self._ep_metric_buffers.get(key):
                self.logger.record(name, safe_mean(list(self._ep_metric_buffers[key])))
        self.logger.record("itpm/n_units", itpm.n_units)
        self.logger.record("itpm/n_edges", itpm.n_edges)
        self.logger.record("itpm/mean_degree", itpm.mean_degree)
        self.logger.record("itpm/units_created", itpm.n_units - self._n_units_at_dump)
        self._n_units_at_dump = itpm.n_units
        if self._td_count:
            self.logger.record("train/td_error", self._td_abs_sum / self._td_count)
        self._td_abs_sum, self._td_count = 0.0, 0
        self.logger.record("train/avg_reward", self.policy.learner.rho)
        self.logger.record("train/learning_rate", self.lr_schedule(self._current_progress_remaining))
        self.logger.record("time/fps", fps)
        self.logger.record("time/time_elapsed", int(time_elapsed), exclude="tensorboard")
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(step=self.num_timesteps)

    # ------------------------------------------------------------ save / load
    # The constructor arguments restored from a model file: (argument, attribute in the file).
    _SAVED_ARGUMENTS: ClassVar[tuple[tuple[str, str], ...]] = (
        ("learning_rate", "learning_rate"),
        ("receptive_field", "receptive_field"),
        ("initial_q", "initial_q"),
        ("nearest_lr", "nearest_lr"),
        ("neighbor_lr", "neighbor_lr"),
        ("exploration_rate", "exploration_rate"),
        ("trace_decay", "trace_decay"),
        ("gamma", "gamma"),
        ("average_reward_lr", "average_reward_lr"),
        ("n_actions", "n_actions"),
        ("action_mode", "action_mode"),
        ("reward_mode", "reward_mode"),
        ("reflex", "reflex"),
        ("max_units", "max_units"),
        ("observation_scale", "observation_scale"),
        ("other_q_fraction", "other_q_fraction"),
    )

    def save(
        self,
        path: str | pathlib.Path | io.BufferedIOBase,
        exclude: Iterable[str] | None = None,
        include: Iterable[str] | None = None,
    ) -> None:
        """
        Save the model atomically in sb3-cq's pickle-free format (``sb3_cq.serialization``).

        The file has SB3's zip layout (``data``, ``policy.pth``, ``pytorch_variables.pth``,
        ``_stable_baselines3_version``, ``system_info.txt``) plus ``sb3_cq_format.json`` (format version and
        SHA-256 of every entry). The map and the learner's state (units, edges, Q-values, traces, ρ, β, the
        current pair and the learner's RNG) are plain tensors in ``policy.pth``; every other attribute is
        plain JSON (spaces, schedules and the reflex as data). It is written to a temporary file in the same
        folder, fsynced and renamed over ``path``, so a failing save never damages the previous file. A save
        killed with SIGKILL leaves its temporary file (``.<name>.<12 hex digits>.tmp``) behind: the next save
        to the same path removes such files when they are older than 60 s
        (``sb3_cq.serialization.STALE_TEMPORARY_SECONDS``; a save in progress elsewhere is younger).

        :param path: Where to save (``.zip`` is added when there is no suffix), or a binary file object.
        :param exclude: Names of attributes not to save, in addition to the default ones.
        :param include: Names of attributes to save even if they are excluded by default.
        """
        data = self.__dict__.copy()
        excluded = set(exclude or ()).union(self._excluded_save_params())
        if include is not None:
            excluded = excluded.difference(include)
        state_dicts, torch_variables = self._get_torch_save_params()
        excluded.update(name.split(".")[0] for name in (*state_dicts, *torch_variables))
        for name in excluded:
            data.pop(name, None)
        variables = {name: recursive_getattr(self, name) for name in torch_variables}
        write_model_file(path, data, self.get_parameters(), variables)

    @classmethod
    def load(  # type: ignore[override]
        cls: type[SelfContinuousActionQ],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        allow_pickle: bool = False,
        **kwargs: Any,
    ) -> SelfContinuousActionQ:
        """
        Load a model saved by :meth:`save`, without running any code from the file.

        Only plain data is read: tensors with ``torch.load(weights_only=True)``, JSON for the rest, and the
        classes that ``sb3_cq.serialization.describe_import_policy()`` lists (the policy class, the reflex
        class, SB3's schedules). Everything is checked before the model is built; any problem raises a
        ``sb3_cq.serialization.ModelFileError`` (a ``ValueError``) saying what is wrong: a truncated or
        corrupted file, a foreign format, an unsupported format version, a pickled entry (named), spaces
        that do not match ``env`` (which space), or a map state that does not fit. Nothing is changed
        then: not the file, not ``env``, not the global random generators.

        :param path: The file (``.zip`` is tried when there is no suffix), or a binary file object.
        :param env: The env to continue learning in (None: predict only); its spaces must equal the saved
            ones.
        :param device: Kept for SB3's signature (everything runs in numpy).
        :param custom_objects: Values replacing the saved attributes of the same names, which are then not
            read (e.g. ``{"learning_rate": 0.05}`` for a file whose schedule was pickled).
        :param print_system_info: Print the saving and the current system's information.
        :param force_reset: Reset ``env`` before learning (SB3's default; the env is seeded with the model's
            seed, as SB3 does). ``force_reset=False`` resumes exactly where the file left off: the saved last
            observation and the learner's current pair are kept and ``env`` is not touched, so it must be in
            the state it was at saving time (e.g. the same env object, or a copy of it).
        :param allow_pickle: Unpickle pickled entries (files written by SB3's generic ``save``, or attributes
            that had no plain form). Unpickling runs code from the file: only for files you trust.
        :param kwargs: Attributes to change on the loaded model.
        :return: The loaded model.
        """
        model_file = read_model_file(path, allow_pickle=allow_pickle, custom_objects=custom_objects)
        data, params = model_file.data, model_file.params
        label = str(path) if isinstance(path, (str, pathlib.Path)) else repr(path)
        if print_system_info:
            print("== SAVED MODEL SYSTEM INFO ==")
            print(model_file.system_info)
            print("== CURRENT SYSTEM INFO ==")
            get_system_info()
        policy_class = cls._check_loaded(data, params, label)
        if "policy_kwargs" in kwargs and kwargs["policy_kwargs"] != data.get("policy_kwargs"):
            raise ValueError(
                f"the given policy_kwargs {kwargs['policy_kwargs']} differ from the saved ones "
                f"{data.get('policy_kwargs')}"
            )
        vec_env = None
        if env is not None:
            vec_env = cls._wrap_env(env, data.get("verbose", 0))
            check_spaces_match(
                data["observation_space"],
                data["action_space"],
                vec_env.observation_space,
                vec_env.action_space,
            )
            saved_envs = data.get("n_envs", 1)
            if vec_env.num_envs != saved_envs and not force_reset:
                raise ValueError(
                    f"force_reset=False resumes the saved robots exactly, but the file was saved with "
                    f"n_envs={saved_envs} and the env has n_envs={vec_env.num_envs}: pass an env with "
                    f"{saved_envs} envs, or force_reset=True to start fresh episodes"
                )
        arguments = {arg: data[attr] for arg, attr in cls._SAVED_ARGUMENTS if attr in data}
        rng_states = (random.getstate(), np.random.get_state(), th.get_rng_state())
        try:
            # built without the env: the env is only attached once everything has loaded; the constructor
            # checks the saved hyperparameters as it checks any (check_hyperparameters)
            try:
                model = cls(
                    policy=policy_class, env=None, device=device, _init_setup_model=False, **arguments
                )
            except (ValueError, TypeError) as error:
                raise CorruptModelFileError(f"{label}: a saved hyperparameter is invalid: {error}") from error
            excluded = set(model._excluded_save_params())
            model.__dict__.update({key: value for key, value in data.items() if key not in excluded})
            model.__dict__.update(kwargs)
            model.policy_class = policy_class  # the class itself, not a saved alias
            model.env = None
            try:
                check_spaces(model.observation_space, model.action_space, model.action_mode, model.n_actions)
                if model.reflex is not None and model.reflex != NO_REFLEX:
                    actions = action_values(model.action_space, model.n_actions)
                    check_reflex(model.reflex, model.observation_space, model.action_space, actions)
            except ValueError as error:
                raise WrongFormatError(f"{label}: the saved model is inconsistent: {error}") from error
            try:
                model._setup_model()
            except (ValueError, TypeError, OverflowError) as error:
                raise CorruptModelFileError(
                    f"{label}: the saved model cannot be rebuilt: {error!r}"
                ) from error
            try:
                model.set_parameters(params, exact_match=True, device=device)
            except (RuntimeError, ValueError, KeyError, TypeError, IndexError) as error:
                raise CorruptModelFileError(
                    f"{label}: the saved map state does not fit the model: {error}"
                ) from error
        except BaseException:
            random.setstate(rng_states[0])
            np.random.set_state(rng_states[1])
            th.set_rng_state(rng_states[2])
            raise
        if vec_env is not None:
            model.n_envs = vec_env.num_envs  # SB3's load does the same before set_env
            model.policy.learner.set_n_slots(vec_env.num_envs)
            model.set_env(vec_env, force_reset=force_reset)
            if force_reset and model.seed is not None:
                vec_env.seed(model.seed)  # as SB3's load: the env's next reset uses the model's seed
        return model

    def set_parameters(
        self,
        load_path_or_dict: str | pathlib.Path | io.BufferedIOBase | dict[str, Any],
        exact_match: bool = True,
        device: th.device | str = "auto",
    ) -> None:
        """
        Load the map and learner state from a model file or from ``get_parameters()``'s dictionary.

        A file is read as :meth:`load` reads it (``sb3_cq.serialization.read_model_file``: checksums, size
        limits, tensors only) and every entry of the state is checked before anything changes: a damaged
        or hostile file raises a ``sb3_cq.serialization.ModelFileError`` and leaves the model as it was.

        :param load_path_or_dict: A model file (path or binary file object) or a dict of state dicts.
        :param exact_match: Every module's state must be given, with exactly its entries.
        :param device: Kept for SB3's signature.
        """
        if isinstance(load_path_or_dict, dict):
            super().set_parameters(load_path_or_dict, exact_match=exact_match, device=device)
            return
        label = (
            str(load_path_or_dict)
            if isinstance(load_path_or_dict, (str, pathlib.Path))
            else repr(load_path_or_dict)
        )
        params = read_model_file(load_path_or_dict).params
        try:
            super().set_parameters(params, exact_match=exact_match, device=device)
        except ModelFileError as error:
            raise type(error)(f"{label}: {error}") from error
        except (RuntimeError, ValueError, KeyError, TypeError, IndexError) as error:
            raise CorruptModelFileError(
                f"{label}: the saved map state does not fit the model: {error}"
            ) from error

    # attribute -> (check, what is expected): the scalars and buffers SB3's code and ours read later
    _ATTRIBUTE_CHECKS: ClassVar[dict[str, tuple[Any, str]]] = {
        "num_timesteps": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
        "_total_timesteps": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
        "_num_timesteps_at_start": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
        "_episode_num": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
        "_n_updates": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
        "_n_units_at_dump": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
        "_td_count": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
        "_td_abs_sum": (lambda v: _is_finite(v) and v >= 0, "a finite number >= 0"),
        "_current_progress_remaining": (lambda v: _is_finite(v) and -1.0 <= v <= 1.0, "a number in [-1, 1]"),
        "_stats_window_size": (lambda v: _is_int(v) and 1 <= v <= 10**7, "an integer in [1, 10**7]"),
        "verbose": (lambda v: _is_int(v) and 0 <= v <= 2, "0, 1 or 2"),
        "seed": (lambda v: v is None or (_is_int(v) and 0 <= v < 2**32), "None or an integer in [0, 2**32)"),
        "start_time": (_is_finite, "a finite number (nanoseconds)"),
        "n_envs": (lambda v: _is_int(v) and 1 <= v <= MAX_ROBOTS, f"an integer in [1, {MAX_ROBOTS}]"),
        "use_sde": (lambda v: v is False, "False"),
        "_tiny_map_warned": (lambda v: isinstance(v, (bool, np.bool_)), "a bool"),
        "sde_sample_freq": (_is_int, "an integer"),
        "action_noise": (lambda v: v is None, "None"),
        "tensorboard_log": (lambda v: v is None or isinstance(v, str), "None or a path"),
        "policy_kwargs": (lambda v: isinstance(v, dict) and all(isinstance(k, str) for k in v), "a dict"),
        "_last_original_obs": (lambda v: v is None, "None"),
        "ep_info_buffer": (
            lambda v: (
                v is None
                or (
                    isinstance(v, deque)
                    and all(
                        isinstance(ep, dict) and _is_finite(ep.get("r")) and _is_finite(ep.get("l"))
                        for ep in v
                    )
                )
            ),
            "None or a deque of episode dicts with finite 'r' and 'l'",
        ),
        "ep_success_buffer": (
            lambda v: (
                v is None
                or (isinstance(v, deque) and all(isinstance(x, (bool, np.bool_)) or _is_finite(x) for x in v))
            ),
            "None or a deque of bools or numbers",
        ),
        "_ep_metric_buffers": (
            lambda v: (
                isinstance(v, dict)
                and all(isinstance(b, deque) and all(_is_finite(x) for x in b) for b in v.values())
            ),
            "a dict of deques of finite numbers",
        ),
    }

    @classmethod
    def _check_loaded_attributes(cls, data: dict[str, Any], label: str) -> None:
        """The attributes restored from a file that no constructor checks: types and ranges."""
        for name, (check, expected) in cls._ATTRIBUTE_CHECKS.items():
            if name in data and not check(data[name]):
                raise CorruptModelFileError(
                    f"{label}: the saved attribute {name!r} is {_describe(data[name])}: expected {expected}"
                )
        if (data.get("ep_info_buffer") is None) != (data.get("ep_success_buffer") is None):
            raise CorruptModelFileError(
                f"{label}: the saved attributes 'ep_info_buffer' and 'ep_success_buffer' must be both None"
                " (never learnt) or both deques"
            )
        n_envs = int(data.get("n_envs", 1))
        shape = (n_envs, *data["observation_space"].shape)
        last_obs = data.get("_last_obs")
        if last_obs is not None and not (
            isinstance(last_obs, np.ndarray)
            and last_obs.shape == shape
            and last_obs.dtype.kind in "fiu"
            and np.isfinite(last_obs).all()
        ):
            raise CorruptModelFileError(
                f"{label}: the saved attribute '_last_obs' is {_describe(last_obs)}: expected None or a"
                f" finite numeric array of shape {shape}"
            )
        starts = data.get("_last_episode_starts")
        if starts is not None and not (
            isinstance(starts, np.ndarray) and starts.shape == (n_envs,) and starts.dtype == np.bool_
        ):
            raise CorruptModelFileError(
                f"{label}: the saved attribute '_last_episode_starts' is {_describe(starts)}: expected"
                f" None or a bool array of shape ({n_envs},)"
            )

    @classmethod
    def _check_loaded(cls, data: dict[str, Any], params: dict[str, Any], label: str) -> type[ITPMPolicy]:
        """The checks of a decoded model file that need no model: what it holds, and of which types."""
        missing = [key for key in ("policy_class", "observation_space", "action_space") if key not in data]
        if missing or "policy" not in params:
            raise WrongFormatError(
                f"{label} is not a ContinuousActionQ model file: missing {missing or ['policy.pth']}"
            )
        policy_class = data["policy_class"]
        if isinstance(policy_class, str):
            policy_class = cls.policy_aliases.get(policy_class, policy_class)
        if not (isinstance(policy_class, type) and issubclass(policy_class, ITPMPolicy)):
            raise WrongFormatError(f"{label}: the saved policy {policy_class!r} is not an ITPMPolicy")
        shadowing = sorted(key for key in data if hasattr(cls, key) or not key.isidentifier())
        if shadowing:
            # save() writes instance attributes only: a name of a method or class attribute is not ours
            raise WrongFormatError(f"{label}: entries {shadowing} would replace methods or class attributes")
        for key in ("observation_space", "action_space"):
            if not isinstance(data[key], spaces.Space):
                raise WrongFormatError(f"{label}: the saved {key} is not a gymnasium space: {data[key]!r}")
        extra = params["policy"].get("_extra_state") if isinstance(params["policy"], dict) else None
        if not isinstance(extra, dict):
            raise WrongFormatError(f"{label}: policy.pth holds no map state")
        rng = extra.get("rng_state")
        try:
            bit_generator = json.loads(rng)["bit_generator"] if isinstance(rng, str) else None
        except (ValueError, KeyError, TypeError):
            bit_generator = None
        if bit_generator not in ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64"):
            raise CorruptModelFileError(
                f"{label}: policy.pth: _extra_state: entry 'rng_state': expected a numpy bit generator's"
                f" state (the learner's random state), got {_describe(rng)}"
            )
        cls._check_loaded_attributes(data, label)
        return policy_class
