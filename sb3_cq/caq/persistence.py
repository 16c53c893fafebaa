"""Saving and loading a ContinuousActionQ in sb3-cq's pickle-free model format (``sb3_cq.serialization``).

``ModelFileMixin`` gives the algorithm ``save``, ``load`` and ``set_parameters``: the file is SB3's zip
layout, written and read with ``sb3_cq.serialization.write_model_file``/``read_model_file``; which
attributes are saved follows SB3's hooks (``_excluded_save_params``, ``_get_torch_save_params``), and
everything read is checked (``_check_loaded``, ``_check_loaded_attributes``) before a model is built.
"""

from __future__ import annotations

import io
import json
import pathlib
import random
from collections import deque
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.save_util import recursive_getattr
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.utils import get_system_info

from sb3_cq.caq.policies import ITPMPolicy
from sb3_cq.common.validation import NO_REFLEX, action_values, check_reflex, check_spaces
from sb3_cq.learners.td import BIT_GENERATORS, MAX_ROBOTS
from sb3_cq.serialization import (
    CorruptModelFileError,
    ModelFileError,
    WrongFormatError,
    check_spaces_match,
    read_model_file,
    write_model_file,
)

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

    from sb3_cq.caq.caq import ContinuousActionQ

    # for the type checker the mixin is the BaseAlgorithm it is mixed into (ContinuousActionQ's bases)
    _MixinBase = BaseAlgorithm
else:
    _MixinBase = object

__all__ = ["ModelFileMixin"]

SelfModelFile = TypeVar("SelfModelFile", bound="ModelFileMixin")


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


def _without_zoo_placeholders(custom_objects: dict[str, Any] | None) -> dict[str, Any] | None:
    """``custom_objects`` without RL Zoo's placeholders for the pickled schedules of old SB3 files.

    The zoo's enjoy and record_video load every model with ``{"learning_rate": 0.0, "lr_schedule":
    lambda _: 0.0, "clip_range": lambda _: 0.0}`` (rl_zoo3/enjoy.py, rl_zoo3/record_video.py). A CAQ file
    keeps its schedule as plain data, and α = 0 is not a CAQ learning rate, so that exact set (recognised
    by ``clip_range``, a PPO setting CAQ has no use for, beside ``learning_rate == 0.0``) is dropped;
    anything else a caller passes is kept and checked as usual.
    """
    if not custom_objects or "clip_range" not in custom_objects or custom_objects.get("learning_rate") != 0.0:
        return custom_objects
    placeholders = ("learning_rate", "lr_schedule", "clip_range")
    return {key: value for key, value in custom_objects.items() if key not in placeholders} or None


class ModelFileMixin(_MixinBase):
    """save / load / set_parameters of ContinuousActionQ (listed before ``BaseAlgorithm`` in its bases)."""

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
        ("blend_scale", "blend_scale"),
        ("reflex_refinement", "reflex_refinement"),
        ("neighbor_smoothing", "neighbor_smoothing"),
        ("exploration_bonus", "exploration_bonus"),
        ("replay_size", "replay_size"),
        ("replay_updates", "replay_updates"),
        ("reflex_advice", "reflex_advice"),
        ("insert_at_failures", "insert_at_failures"),
        ("insert_at_exploratory_failures", "insert_at_exploratory_failures"),
        ("failure_field", "failure_field"),
        ("predict_failure_field", "predict_failure_field"),
        ("reflex_as_action", "reflex_as_action"),
        ("reflex_action_lead", "reflex_action_lead"),
        ("reflex_lead_at_failures", "reflex_lead_at_failures"),
        ("reflex_yields_at_failures", "reflex_yields_at_failures"),
        ("fixed_action_exploration", "fixed_action_exploration"),
        ("fixed_action_exploration_radius", "fixed_action_exploration_radius"),
        ("fixed_action_optimism", "fixed_action_optimism"),
        ("fixed_action_sample_average", "fixed_action_sample_average"),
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
    def load(
        cls: type[SelfModelFile],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        allow_pickle: bool = False,
        **kwargs: Any,
    ) -> SelfModelFile:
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
            read (e.g. ``{"learning_rate": 0.05}`` for a file whose schedule was pickled). RL Zoo's
            placeholders (``learning_rate=0.0`` with ``lr_schedule`` and ``clip_range``) are ignored.
        :param print_system_info: Print the saving and the current system's information.
        :param force_reset: Reset ``env`` before learning (SB3's default; the env is seeded with the model's
            seed, as SB3 does). ``force_reset=False`` resumes exactly where the file left off: the saved last
            observation and the learner's current pair are kept and ``env`` is not touched, so it must be in
            the state it was at saving time (e.g. the same env object, or a copy of it).
        :param allow_pickle: Unpickle pickled entries (files written by SB3's generic ``save``, or attributes
            that had no plain form). Unpickling runs code from the file: only for files you trust.
        :param kwargs: Attributes to change on the loaded model. ``tensorboard_log`` is not read from the
            file (learn() would create folders at a path the file chose): pass ``tensorboard_log=...`` here
            to log the loaded model's learning, as RL Zoo does when it continues a trained agent.
        :return: The loaded model.
        """
        custom_objects = _without_zoo_placeholders(custom_objects)
        model_file = read_model_file(
            path, allow_pickle=allow_pickle, custom_objects=custom_objects, reserved=cls._reserved_name
        )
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
                model = cast("type[ContinuousActionQ]", cls)(  # the class this mixin is part of
                    policy=policy_class, env=None, device=device, _init_setup_model=False, **arguments
                )
            except (ValueError, TypeError) as error:
                raise CorruptModelFileError(f"{label}: a saved hyperparameter is invalid: {error}") from error
            excluded = set(model._excluded_save_params())
            model.__dict__.update({key: value for key, value in data.items() if key not in excluded})
            # a path from the file is not used: learn() would create folders where the file says
            model.tensorboard_log = None
            model.__dict__.update(kwargs)
            model.policy_class = policy_class  # the class itself, not a saved alias
            model.env = None
            try:
                check_spaces(model.observation_space, model.action_space, model.action_mode, model.n_actions)
                if model.reflex is not None and model.reflex != NO_REFLEX:
                    actions = action_values(model.action_space, model.n_actions)
                    obs_space = cast(spaces.Box, model.observation_space)  # check_spaces: a 1-D Box
                    check_reflex(model.reflex, obs_space, model.action_space, actions)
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
            model.policy.learner.set_n_robots(vec_env.num_envs)
            model.set_env(vec_env, force_reset=force_reset)
            if force_reset and model.seed is not None:
                vec_env.seed(model.seed)  # as SB3's load: the env's next reset uses the model's seed
        return cast(SelfModelFile, model)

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
        "reflex": (lambda v: not isinstance(v, type), "a reflex object (or None, 'none'), not a class"),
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
    def _reserved_name(cls, key: str) -> bool:
        """Whether a file's ``data`` entry ``key`` may not be restored: save() writes instance attributes
        only, so a name of a method or class attribute (or no identifier at all) is not ours. Checked by
        ``read_model_file`` before any entry is decoded."""
        return hasattr(cls, key) or not key.isidentifier()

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
        if bit_generator not in BIT_GENERATORS:
            raise CorruptModelFileError(
                f"{label}: policy.pth: _extra_state: entry 'rng_state': expected a numpy bit generator's"
                f" state (the learner's random state), got {_describe(rng)}"
            )
        cls._check_loaded_attributes(data, label)
        return policy_class
