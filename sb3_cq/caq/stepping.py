"""How ``ContinuousActionQ.learn`` steps its envs, and the checks of what they return.

``learn()`` steps any VecEnv through its own ``step``. A bare ``DummyVecEnv`` of one env, the paper's single
robot and what SB3 builds for a plain Gymnasium env, is stepped by ``one_env_step`` instead: the same
semantics as ``DummyVecEnv.step_wait`` (``TimeLimit.truncated``, ``terminal_observation``, auto-reset,
float32 rewards) without its deepcopy of the infos, the largest per-step cost of the VecEnv layer
(``benchmarks/scripts/learn_speed.py`` measures the two). Each check raises a ``ValueError`` naming the env,
what was wrong and what was expected, before anything is learnt from the step; ``learn()`` adds the step.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from numbers import Integral
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from sb3_cq.caq.vec_workers import step_vec_env
from sb3_cq.common.validation import (  # FLOAT32_MAX: the largest |z| DummyVecEnv's float32 rewards hold
    FLOAT32_MAX,
    blend_scale_at,
    brief,
    check_learning_rate,
    exploration_bonus_at,
    fixed_action_exploration_at,
)

if TYPE_CHECKING:
    from sb3_cq.learners.robot import Robot

__all__ = [
    "FLOAT32_MAX",
    "StepInputError",
    "action_reader",
    "check_failure_flag",
    "check_rewards",
    "checked_vec_env_step",
    "env_stepper",
    "one_env_step",
    "option_schedule_setters",
    "schedule_setters",
]

_FLOAT32 = np.dtype(np.float32)


class StepInputError(ValueError):
    """An env returned a malformed reward or observation (``learn()`` adds the env step to the message)."""


def _reward_problem(reward: Any) -> str | None:
    # what is wrong with one env's reward, or None (one real number whose float32 value is finite)
    if isinstance(reward, float):  # the common case (float, numpy.float64), checked with no numpy call
        return None if math.isfinite(reward) and abs(reward) <= FLOAT32_MAX else "is not finite in float32"
    value = np.asarray(reward)
    if value.dtype.kind not in "biuf" or value.size != 1:
        return f"has dtype {value.dtype} and shape {value.shape}"
    number = float(value.reshape(-1)[0])
    return None if math.isfinite(number) and abs(number) <= FLOAT32_MAX else "is not finite in float32"


def reward_error(reward: Any, env_index: int) -> StepInputError:
    """The error for an env's malformed reward (``_reward_problem``)."""
    return StepInputError(
        f"env {env_index} returned the reward {reward!r:.100}, which"
        f" {_reward_problem(reward)}: expected one real number z with |z| <= {FLOAT32_MAX:.4g} (rewards are"
        " stored as float32, as SB3's DummyVecEnv stores them); nothing was learnt from this step"
    )


def check_rewards(rewards: Any) -> list[float]:
    """The rewards of one vector step as Python floats, after checking that each is finite in float32.

    :raises StepInputError: for the first malformed reward, before any transition is learnt
    """
    if type(rewards) is np.ndarray and rewards.dtype is _FLOAT32 and rewards.ndim == 1:
        values = rewards.tolist()  # what DummyVecEnv and one_env_step return: no conversion
    else:
        try:
            values = np.asarray(rewards, dtype=np.float32).reshape(-1).tolist()
        except (TypeError, ValueError, OverflowError):
            values = None
        if values is not None and len(values) != np.size(rewards):
            values = None  # a reward was not one real number
    if values is None:
        raw = np.asarray(rewards, dtype=object).reshape(-1)
        bad = next((k for k, z in enumerate(raw) if _reward_problem(z) is not None), 0)
        raise reward_error(raw[bad], bad)
    for k, z in enumerate(values):
        if not math.isfinite(z):
            raise reward_error(np.asarray(rewards).reshape(-1)[k], k)
    return values


def _one_number(value: Any) -> Any:
    """A size-1 numeric array or numpy scalar as a Python scalar; anything else unchanged."""
    if isinstance(value, np.ndarray | np.generic) and np.size(value) == 1 and value.dtype.kind in "biuf":
        return np.asarray(value).reshape(()).item()
    return value


def check_failure_flag(value: Any, env_index: int, step: int) -> bool:
    """``info["failure"]`` from an env as a bool: True/False (Python or numpy), 0/1, or a size-1 array of
    those, else a ValueError naming the env, the step and the value (instead of numpy's "truth value of an
    array is ambiguous").

    :param value: the info entry (an absent entry is False: pass ``info.get("failure", False)``)
    :param env_index: the env's index in the VecEnv
    :param step: the step (``num_timesteps``) it was returned at
    :return: whether the step was a failure
    """
    flag = _one_number(value)
    if isinstance(flag, bool):
        return flag
    if isinstance(flag, Integral) and flag in (0, 1):
        return bool(flag)
    shape = f" of shape {np.shape(value)}" if isinstance(value, np.ndarray) else ""
    raise ValueError(
        f"info['failure'] of env {env_index} at step {step} is {type(value).__name__}{shape} {brief(value)}:"
        " expected True or False (or 0/1)"
    )


def checked_vec_env_step(
    vec_env: VecEnv, actions: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
    """``vec_env.step(actions)`` (SB3's VecEnvStepReturn) with the rewards checked (``check_rewards``) and as
    float32, as DummyVecEnv stores them (SubprocVecEnv stacks them as float64): the same run whichever VecEnv
    steps the envs; a dead SubprocVecEnv worker raises ``sb3_cq.caq.vec_workers.DeadWorkerError``, which
    names it and says that the map is consistent and learning can resume."""
    new_obs, rewards, dones, infos = step_vec_env(vec_env, actions)  # a dead worker: DeadWorkerError
    check_rewards(rewards)
    # the learner's observation space is a 1-D Box (check_spaces): its VecEnv observations are one array
    return cast(np.ndarray, new_obs), np.asarray(rewards, dtype=np.float32), dones, infos


def _raised_by_monitor(error: BaseException) -> bool:
    # whether the innermost frame of the error's traceback is SB3's Monitor.step (its float(reward))
    tb = error.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    name = tb.tb_frame.f_code.co_filename if tb is not None else ""
    return name.replace("\\", "/").endswith("stable_baselines3/common/monitor.py")


def one_env_step(
    vec_env: DummyVecEnv, obs_dtype: np.dtype, actions: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
    """``vec_env.step(actions)`` (SB3's VecEnvStepReturn) for a DummyVecEnv of one env, with
    ``DummyVecEnv.step_wait``'s semantics but no deepcopy of the info, the reward checked as
    ``check_rewards`` checks it.

    :raises StepInputError: for a malformed reward or observation (naming it and what was expected)
    """
    env = vec_env.envs[0]
    try:
        obs, reward, terminated, truncated, info = env.step(actions[0])
    except (TypeError, ValueError, OverflowError) as error:
        if not _raised_by_monitor(error):
            raise
        raise StepInputError(
            f"env 0 returned a reward that SB3's Monitor (which learn() puts around an env) could not read as"
            f" one number ({error}): expected one real number z with |z| <= {FLOAT32_MAX:.4g}"
        ) from None
    if not (type(reward) is float and abs(reward) <= FLOAT32_MAX) and _reward_problem(reward) is not None:
        raise reward_error(reward, 0)  # (abs(nan) <= FLOAT32_MAX is False: NaN and inf take the check)
    done = terminated or truncated
    info["TimeLimit.truncated"] = truncated and not terminated
    if done:
        info["terminal_observation"] = obs
        obs, vec_env.reset_infos[0] = env.reset()
    try:
        batch = np.array(obs, dtype=obs_dtype)[None]
    except (TypeError, ValueError, OverflowError) as error:
        raise StepInputError(
            f"env 0 returned the observation {obs!r:.100}: expected numbers of dtype {obs_dtype} ({error})"
        ) from None
    # the reward and done through the VecEnv's own buffers, copied out (as DummyVecEnv.step_wait returns them)
    vec_env.buf_rews[0], vec_env.buf_dones[0] = reward, done
    return batch, vec_env.buf_rews.copy(), vec_env.buf_dones.copy(), [info]


def schedule_setters(model: Any) -> list[Callable[[float], None]]:
    """For α, κ, c and ε_f given as schedules (in that order), the setters ``learn()`` calls before every env
    step with the progress remaining (α checked each time, ``check_learning_rate``); built once per
    ``learn()``, none for constants.

    :param model: the ``ContinuousActionQ`` that learns
    """
    learner = model.policy.learner
    setters: list[Callable[[float], None]] = []
    if callable(model.learning_rate):
        setters.append(
            lambda at: setattr(learner, "learning_rate", check_learning_rate(model.lr_schedule, at))
        )
    return setters + option_schedule_setters(model)


def option_schedule_setters(model: Any) -> list[Callable[[float], None]]:
    """The setters of :func:`schedule_setters` for κ, c and ε_f alone: ``learn()`` also calls them once where
    learning stopped, so the learner holds the values a model loaded from a file of it has.

    :param model: the ``ContinuousActionQ`` that learns
    """
    learner = model.policy.learner
    setters: list[Callable[[float], None]] = []
    if callable(model.blend_scale):
        setters.append(lambda at: learner.set_blend_scale(blend_scale_at(model.blend_scale, at)))
    if callable(model.exploration_bonus):
        setters.append(
            lambda at: learner.set_exploration_bonus(exploration_bonus_at(model.exploration_bonus, at))
        )
    if callable(model.fixed_action_exploration):
        setters.append(
            lambda at: learner.set_fixed_action_exploration(
                fixed_action_exploration_at(model.fixed_action_exploration, at)
            )
        )
    return setters


def env_stepper(vec_env: VecEnv, obs_space: spaces.Box) -> Callable[[np.ndarray], Any]:
    """How ``learn()`` steps the envs (chosen once per call): the VecEnv's own step
    (``checked_vec_env_step``), or, for a bare DummyVecEnv of one env, its single env stepped directly
    (``one_env_step``).

    :param vec_env: the model's VecEnv
    :param obs_space: the learner's observation space (a 1-D Box: ``check_spaces``)
    """
    if type(vec_env) is not DummyVecEnv or vec_env.num_envs != 1:
        return functools.partial(checked_vec_env_step, vec_env)
    return functools.partial(one_env_step, vec_env, obs_space.dtype)


def action_reader(
    robots: Sequence[Robot], action_space: spaces.Space, reflex_column: int = -1
) -> Callable[[], np.ndarray]:
    """A function giving the action a of each robot's current pair, in the env's action space (a batch for
    the VecEnv): its index (+ the space's start) for a Discrete space, its value for a Box.

    :param robots: the learner's robots (``TDLearner.robots``), one per env
    :param action_space: the env's action space (Discrete, or a Box of one command: ``check_spaces``)
    :param reflex_column: R's column with ``reflex_as_action`` (``TDLearner.reflex_column``; -1: none): a
        pair on R takes the reflex's action, ``robot.reflex_choice``
    """
    if isinstance(action_space, spaces.Discrete):
        start = int(action_space.start)
        if reflex_column >= 0:  # reflex_as_action: R's index is the reflex's action in the situation
            return lambda: np.array(
                [(r.reflex_choice if r.pair.best == reflex_column else r.pair.best) + start for r in robots]
            )
        if len(robots) == 1:  # the paper's single robot (a list comprehension costs a call per step)
            robot = robots[0]
            return lambda: np.array([robot.pair.best + start])
        return lambda: np.array([robot.pair.best + start for robot in robots])
    dtype = action_space.dtype
    if len(robots) == 1:
        robot = robots[0]

        def one_action() -> np.ndarray:
            # a fresh (1, 1) array each step (callbacks may keep it), filled by item assignment: the same
            # float32/float64 rounding as np.array([[a]], dtype), at half its cost (no nested-list parsing)
            actions = np.empty((1, 1), dtype)
            actions[0, 0] = robot.action_value
            return actions

        return one_action
    return lambda: np.array([[robot.action_value] for robot in robots], dtype=dtype)
