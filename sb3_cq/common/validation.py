"""Input checks for ContinuousActionQ: hyperparameters, spaces, observations and the reflex (the options
beyond the paper: ``sb3_cq.common.options``, re-exported here).

Every check raises a ``ValueError`` (``TypeError`` for a value of the wrong kind) whose message names the
argument, the value received and what is expected. They are called by the constructor before any work,
by ``learn()`` on every observation the env returns, and by ``predict()``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from numbers import Integral, Real
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_cq.common.options import (
    blend_scale_at,
    check_failure_field,
    check_neighbor_smoothing,
    check_options,
    check_reflex_refinement,
    check_replay,
    exploration_bonus_at,
    fixed_action_exploration_at,
)
from sb3_cq.common.values import MAX_INITIAL_Q, NO_REFLEX, bounded, brief, finite_number
from sb3_cq.learners.td import ACTION_MODES, REWARD_MODES
from sb3_cq.map.limits import MAX_ABS_VALUE

__all__ = [
    "ACTION_MODES",
    "MAX_ACTIONS",
    "MAX_INITIAL_Q",
    "MAX_OBSERVATION_SCALE",
    "MAX_OBS_DIM",
    "MIN_OBSERVATION_SCALE",
    "NO_REFLEX",
    "REWARD_MODES",
    "action_values",
    "blend_scale_at",
    "brief",
    "check_failure_field",
    "check_hyperparameters",
    "check_learn_observation",
    "check_learning_rate",
    "check_neighbor_smoothing",
    "check_observation",
    "check_options",
    "check_reflex",
    "check_reflex_refinement",
    "check_replay",
    "check_spaces",
    "exploration_bonus_at",
    "fixed_action_exploration_at",
    "reflex_to_index",
]

MAX_ACTIONS = 1024  # n_actions (M): the paper uses 5; every unit holds 2 M floats
MAX_OBS_DIM = 4096  # observation dimension D: every unit's position is D floats
# observation_scale's per-dimension divisors: the map squares scaled observations, which must stay finite
MIN_OBSERVATION_SCALE = 1e-12
MAX_OBSERVATION_SCALE = 1e12
FLOAT32_MAX = float(np.finfo(np.float32).max)  # rewards are stored as float32 (as DummyVecEnv stores them)


def _rate(name: str, value: Any, symbol: str) -> None:
    v = finite_number(name, value)
    if not 0.0 < v <= 1.0:
        raise ValueError(f"{name} ({symbol}) must be in (0, 1], got {v}")


def _unit_interval(name: str, value: Any, symbol: str) -> None:
    v = finite_number(name, value)
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{name} ({symbol}) must be in [0, 1], got {v}")


#: The hyperparameters ``check_hyperparameters`` checks (ContinuousActionQ's arguments of these names).
HYPERPARAMETERS = (
    "learning_rate", "receptive_field", "initial_q", "nearest_lr", "neighbor_lr", "exploration_rate",
    "trace_decay", "gamma", "average_reward_lr", "n_actions", "action_mode", "reward_mode", "reflex",
    "max_units",
)  # fmt: skip


def check_hyperparameters(hyperparameters: Mapping[str, Any]) -> None:
    """Check every hyperparameter of ContinuousActionQ (the paper's Table 1 gives the defaults).

    :param hyperparameters: ContinuousActionQ's arguments by name, at least those of ``HYPERPARAMETERS``.
    """
    (
        learning_rate, receptive_field, initial_q, nearest_lr, neighbor_lr, exploration_rate, trace_decay,
        gamma, average_reward_lr, n_actions, action_mode, reward_mode, reflex, max_units,
    ) = (hyperparameters[name] for name in HYPERPARAMETERS)  # fmt: skip
    if action_mode not in ACTION_MODES:
        raise ValueError(f"unknown action_mode {action_mode!r}: expected one of {ACTION_MODES}")
    if reward_mode not in REWARD_MODES:
        raise ValueError(f"unknown reward_mode {reward_mode!r}: expected one of {REWARD_MODES}")
    if callable(learning_rate):
        check_learning_rate(learning_rate, 1.0)
    else:
        _rate("learning_rate", learning_rate, "α")
    if finite_number("receptive_field", receptive_field) <= 0.0:
        raise ValueError(f"receptive_field (k_r) must be > 0, got {receptive_field}")
    if finite_number("initial_q", initial_q) <= 0.0:
        raise ValueError(
            f"initial_q (k_q) must be > 0 so that a new unit's greedy action is the reflex's (the others are "
            f"drawn from [0, k_q/2]), got {initial_q}"
        )
    if float(initial_q) > MAX_INITIAL_Q:
        raise ValueError(
            f"initial_q (k_q) must be at most {MAX_INITIAL_Q:g} (sb3_cq.common.validation.MAX_INITIAL_Q: the"
            f" continuous blend squares differences of Q-values, which would overflow), got {initial_q}"
        )
    _unit_interval("nearest_lr", nearest_lr, "δ")  # 0: units stay where they were created
    _unit_interval("neighbor_lr", neighbor_lr, "δ_r")
    _rate("average_reward_lr", average_reward_lr, "β0")
    _unit_interval("exploration_rate", exploration_rate, "ε")
    _unit_interval("trace_decay", trace_decay, "λ")
    g = finite_number("gamma", gamma)
    if not 0.0 <= g < 1.0:
        raise ValueError(f"gamma (γ) must be in [0, 1), got {g}")
    if isinstance(n_actions, bool) or not isinstance(n_actions, Integral):
        raise TypeError(f"n_actions (M) must be an integer, got {n_actions!r}")
    if not 2 <= int(n_actions) <= MAX_ACTIONS:  # int(): exact for an Integral
        raise ValueError(
            f"n_actions (M) must be at least 2 and at most {MAX_ACTIONS}"
            " (sb3_cq.common.validation.MAX_ACTIONS),"
            f" got {n_actions}"
        )
    if action_mode == "continuous" and n_actions < 3:
        raise ValueError(
            f"action_mode='continuous' needs n_actions >= 3 (the blend of section 3.2 uses the best action's "
            f"two neighbours), got {n_actions}"
        )
    if max_units is not None and (
        isinstance(max_units, bool) or not isinstance(max_units, Integral) or max_units < 1
    ):
        raise ValueError(f"max_units must be None or a positive integer, got {max_units!r}")
    if not (reflex is None or reflex == NO_REFLEX or callable(reflex)):
        raise TypeError(
            f"reflex must be None (take the env's `reflex`), {NO_REFLEX!r} (unbiased initialisation) or a "
            f"callable observation -> action, got {brief(reflex)}"
        )


def check_learning_rate(schedule: Callable[[float], Any], progress_remaining: float) -> float:
    """The value of a learning-rate schedule at ``progress_remaining``, checked: a finite α in (0, 1].

    Called by the constructor (at progress 1.0) and by ``learn()`` every time it evaluates a schedule, so
    a schedule that is valid at the start and later returns 50, a negative value or NaN stops learning
    with this error instead of driving the Q-values to inf.

    :raises ValueError: naming the progress and the value
    """
    try:
        value = schedule(progress_remaining)
    except Exception as error:
        raise ValueError(
            f"the learning_rate schedule raised when called with {progress_remaining}: {error!r}"
        ) from error
    # typeshed's numbers.Real lacks the reflected comparisons (__gt__, __ge__) float's need
    if isinstance(value, bool) or not isinstance(value, Real) or not 0.0 < value <= 1.0:  # type: ignore[operator]
        raise ValueError(
            f"the learning_rate schedule's value at progress_remaining {progress_remaining} is {value!r}:"
            " expected a finite number in (0, 1] (α)"
        )
    return float(value)


def check_spaces(
    observation_space: gym.Space, action_space: gym.Space, action_mode: str, n_actions: int
) -> list[float]:
    """
    Check that the env fits the learner and return the M discrete action values.

    Observations must be a 1-D Box (the map's units live in it). Actions: a Box of shape (1,) (M values
    evenly spaced over its bounds, ordered) in either mode, or Discrete(M) (its M actions, in order) in
    discrete mode only. A Box of several commands is learnt as a Discrete grid of its values
    (``sb3_cq.wrappers.action_grid.GridActionWrapper``), which the message for such a Box names.
    """
    if not isinstance(observation_space, spaces.Box):
        raise ValueError(
            f"ContinuousActionQ needs a Box observation space (the map's units are points in it), got "
            f"{observation_space}"
        )
    if len(observation_space.shape) != 1:
        raise ValueError(
            f"ContinuousActionQ needs a 1-D Box observation space, got shape {observation_space.shape}: "
            "flatten it (gymnasium.wrappers.FlattenObservation)"
        )
    if not 1 <= observation_space.shape[0] <= MAX_OBS_DIM:
        raise ValueError(
            f"ContinuousActionQ needs 1 to {MAX_OBS_DIM} observation dimensions"
            f" (sb3_cq.common.validation.MAX_OBS_DIM), got {observation_space.shape[0]}"
        )
    if isinstance(action_space, spaces.Discrete):
        if action_mode == "continuous":
            raise ValueError(
                f"action_mode='continuous' needs a Box action space (the action is a blend of neighbouring "
                f"action values, section 3.2), got {action_space}: use action_mode='discrete'"
            )
        if int(action_space.n) != n_actions:
            raise ValueError(
                f"the env's action space is {action_space} but n_actions={n_actions}: pass "
                f"n_actions={int(action_space.n)}"
            )
        return [float(a) for a in range(int(action_space.n))]
    if isinstance(action_space, spaces.Box):
        if action_space.shape != (1,):
            raise ValueError(
                f"ContinuousActionQ needs a Box action space of shape (1,) (one command, e.g. the steering "
                f"angle), got shape {action_space.shape}: for several commands wrap the env in "
                "sb3_cq.wrappers.action_grid.GridActionWrapper (a grid of discrete actions) and use "
                "action_mode='discrete'"
            )
        low, high = float(action_space.low[0]), float(action_space.high[0])
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"the Box action space needs finite bounds low < high, got [{low}, {high}]")
        return np.linspace(low, high, n_actions).tolist()
    raise ValueError(
        f"ContinuousActionQ supports a Box of shape (1,) or a Discrete action space, got {action_space}"
    )


def action_values(action_space: gym.Space, n_actions: int) -> list[float]:
    """The M discrete action values for an action space already checked by ``check_spaces``."""
    if isinstance(action_space, spaces.Discrete):
        return [float(a) for a in range(int(action_space.n))]
    box = cast(spaces.Box, action_space)  # check_spaces: a Box of shape (1,) when not Discrete
    return np.linspace(float(box.low[0]), float(box.high[0]), n_actions).tolist()


def check_observation(observation: Any, space: spaces.Box) -> tuple[np.ndarray, bool]:
    """
    Check an observation for ``predict()``: one (``space.shape``) or a batch (``(n, *space.shape)``).

    :return: (the observations as a float64 array of shape (n, D), whether a batch was given).
    """
    if isinstance(observation, tuple) and len(observation) == 2 and isinstance(observation[1], dict):
        raise ValueError(
            "You have passed a tuple to the predict() function instead of a Numpy array or a Dict. "
            "You are probably mixing Gym API with SB3 VecEnv API: `obs, info = env.reset()` (Gym) "
            "vs `obs = vec_env.reset()` (SB3 VecEnv). See related issue "
            "https://github.com/DLR-RM/stable-baselines3/issues/1694 and documentation for more information: "
            "https://stable-baselines3.readthedocs.io/en/master/guide/vec_envs.html#vecenv-api-vs-gym-api"
        )
    if isinstance(observation, dict):
        raise ValueError(f"expected an array observation of shape {space.shape}, got a dict")
    obs = np.asarray(observation)
    if obs.dtype.kind not in "fiub":
        raise ValueError(f"observation must be numeric, got dtype {obs.dtype}")
    if obs.shape == space.shape:
        batch, vectorized = obs.reshape(1, -1), False
    elif obs.ndim == 2 and obs.shape[1:] == space.shape:
        batch, vectorized = obs, True
    else:
        raise ValueError(
            f"Unexpected observation shape {obs.shape} for Box environment, please use {space.shape} "
            f"or (n_env, {', '.join(map(str, space.shape))}) for the observation shape."
        )
    batch = batch.astype(np.float64, copy=False)
    if not np.isfinite(batch).all():
        bad = np.argwhere(~np.isfinite(batch))[0].tolist()
        raise ValueError(f"observation contains NaN or inf (first at index {bad if vectorized else bad[1:]})")
    return batch, vectorized


def check_learn_observation(obs: np.ndarray, space: spaces.Box, where: str) -> None:
    """Check an observation returned by the env during ``learn()`` (shape (D,), numeric, finite, and within
    ±MAX_ABS_VALUE, so that the map's squared distances stay finite)."""
    problem = None
    if obs.shape != space.shape:
        problem = f"has shape {obs.shape}, expected {space.shape}"
    elif obs.dtype.kind not in "fiu":
        problem = f"has dtype {obs.dtype}, expected a numeric dtype"
    elif not np.isfinite(obs).all():
        problem = "contains NaN or inf"
    elif obs.size and float(np.abs(obs).max()) > MAX_ABS_VALUE:
        problem = (
            f"holds values beyond ±{MAX_ABS_VALUE:g} (sb3_cq.map.limits.MAX_ABS_VALUE), whose squared"
            " distances"
            " overflow: expected finite values within it (scale the observations, or pass observation_scale)"
        )
    if problem is not None:
        raise ValueError(f"the env's {where} observation {problem}: {obs!r:.200}")


def reflex_to_index(output: Any, action_space: gym.Space, actions: list[float]) -> int:
    """
    Map a reflex's action (in the env's action space) to the nearest of the M discrete actions.

    :raises ValueError: when the action is not a valid action of the space (wrong shape, NaN, outside).
    """
    if isinstance(action_space, spaces.Discrete):
        value = np.asarray(output)
        if value.size != 1 or value.dtype.kind not in "iu":
            raise ValueError(
                f"the reflex returned {brief(output)}, expected one integer action of {action_space}"
            )
        index = int(value.reshape(-1)[0]) - int(action_space.start)
        if not 0 <= index < int(action_space.n):
            raise ValueError(
                f"the reflex returned action {brief(output)}, outside the action space {action_space}"
            )
        return index
    action = np.asarray(output, dtype=np.float64) if np.asarray(output).dtype.kind in "fiu" else None
    if action is None or action.size != 1:
        raise ValueError(
            f"the reflex returned {brief(output)}, expected one action of shape (1,) in {action_space}"
        )
    v = float(action.reshape(-1)[0])
    box = cast(spaces.Box, action_space)  # check_spaces: a Box of shape (1,) when not Discrete
    low, high = float(box.low[0]), float(box.high[0])
    tol = 1e-6 * max(1.0, high - low)
    if not (math.isfinite(v) and low - tol <= v <= high + tol):
        raise ValueError(f"the reflex returned action {v}, outside the action space [{low}, {high}]")
    return int(np.argmin(np.abs(np.asarray(actions) - v)))


def check_reflex(
    reflex: Callable[[np.ndarray], Any],
    observation_space: spaces.Box,
    action_space: gym.Space,
    actions: list[float],
) -> None:
    """Call the reflex once on the centre of the observation space and check what it returns."""
    low = np.where(np.isfinite(observation_space.low), observation_space.low, 0.0)
    high = np.where(np.isfinite(observation_space.high), observation_space.high, 0.0)
    probe = ((low + high) / 2.0).astype(observation_space.dtype)
    try:
        output = reflex(probe)
    except Exception as error:
        raise ValueError(
            f"the reflex {brief(reflex)} raised on the observation {brief(probe.tolist())}:"
            f" {brief(error, 500)}"
        ) from error
    reflex_to_index(output, action_space, actions)


OBSERVATION_SCALES = ("bounds",)  # the named observation_scale settings (besides None and numbers)


def check_observation_scale(observation_scale: Any) -> None:
    """``observation_scale`` is None, "bounds", a number > 0 or a sequence of numbers > 0."""
    if observation_scale is None or observation_scale in OBSERVATION_SCALES:
        return
    if isinstance(observation_scale, str):
        raise ValueError(
            f"observation_scale must be None, 'bounds', a number or a sequence of numbers, "
            f"got {observation_scale!r}"
        )
    values = [observation_scale] if isinstance(observation_scale, Real) else observation_scale
    try:
        numbers = [finite_number("observation_scale", v) for v in values]
    except TypeError as error:
        raise ValueError(f"observation_scale must hold real numbers: {error}") from None
    if not numbers or min(numbers) <= 0.0:
        raise ValueError(f"observation_scale must be > 0 in every dimension, got {observation_scale!r}")


def resolve_observation_scale(
    observation_scale: Any, observation_space: gym.Space | None
) -> list[float] | None:
    """The per-dimension divisor the map applies to observations (None: raw units)."""
    if observation_scale is None or observation_space is None:
        return None
    dim = int(np.prod(observation_space.shape))  # type: ignore[arg-type]
    if isinstance(observation_scale, str) and observation_scale == "bounds":
        low = np.asarray(observation_space.low, dtype=np.float64).reshape(-1)  # type: ignore[attr-defined]
        high = np.asarray(observation_space.high, dtype=np.float64).reshape(-1)  # type: ignore[attr-defined]
        span = high - low
        if not np.all(np.isfinite(span)) or not np.all(span > 0):
            raise ValueError(
                "observation_scale='bounds' needs finite bounds low < high in every dimension of the "
                f"observation space, got low={low.tolist()}, high={high.tolist()}: pass a scale per "
                "dimension instead"
            )
        values: list[Any] = span.tolist()
    elif isinstance(observation_scale, Real):
        values = [float(observation_scale)] * dim
    else:
        values = list(observation_scale)
    if len(values) != dim:
        raise ValueError(
            f"observation_scale has {len(values)} values but the observation space has {dim} dimensions"
        )
    scale = [float(v) for v in values]
    if not all(MIN_OBSERVATION_SCALE <= v <= MAX_OBSERVATION_SCALE for v in scale):
        raise ValueError(
            f"observation_scale must lie in [{MIN_OBSERVATION_SCALE:g}, {MAX_OBSERVATION_SCALE:g}] in every"
            " dimension (sb3_cq.common.validation.MIN_/MAX_OBSERVATION_SCALE: the map squares scaled"
            " observations),"
            f" got {scale if len(scale) <= 8 else [*scale[:8], '...']}"
        )
    return scale


def check_other_q_fraction(other_q_fraction: Any) -> None:
    """f in [0, 1): a new unit's other Q-values lie in [0, f k_q], below the reflex action's k_q."""
    why = (
        "other_q_fraction (f) must be in [0, 1) so that a new unit's greedy action is the reflex's "
        "(its other Q-values are drawn from [0, f k_q])"
    )
    bounded("other_q_fraction", other_q_fraction, lambda f: 0.0 <= f < 1.0, why)
