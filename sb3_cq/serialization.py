"""Safe, atomic model files for ContinuousActionQ.

Stable-Baselines3's generic ``save()`` cloudpickles every attribute that is not JSON (spaces, schedules,
random generators, policy classes) into the ``data`` entry, and its ``load()`` unpickles them: a model file
from someone else can run code on the loading machine. This module writes the same zip layout as SB3
(``data`` JSON, ``policy.pth``, ``pytorch_variables.pth``, ``_stable_baselines3_version``,
``system_info.txt``), plus ``sb3_cq_format.json`` (format name, format version, SHA-256 of every other
entry), and stores everything as plain data:

- tensors in the ``.pth`` entries, read back with ``torch.load(weights_only=True)``;
- numpy arrays and scalars, tuples, deques, sets, gymnasium spaces, numpy random generators and SB3's
  learning-rate schedules as tagged JSON objects (``{":sb3_cq:": kind, ...}``) in ``data``;
- objects such as the reflex as an importable class name plus plain ``get_params()`` values, rebuilt on
  load as ``cls(**params)`` -- but only for the classes listed by :func:`describe_import_policy`.

What :func:`read_model_file` may import (nothing else is ever imported or called):

1. modules of the packages in :data:`TRUSTED_PACKAGES` (``sb3_cq``, ``wallfollow``), and from them only a
   class defined in that very module (``cls.__module__`` equal to the module, so a re-exported
   ``subprocess.Popen`` is refused); an object entry additionally needs a ``get_params`` method;
2. the learning-rate schedule classes in :data:`SCHEDULE_CLASSES` (SB3's ``FloatSchedule``,
   ``ConstantSchedule``, ``LinearSchedule``, RL Zoo's ``SimpleLinearSchedule``), rebuilt from their plain
   attributes;
3. classes the caller registered in this process with :func:`register_safe_class` (no import happens:
   the class is already loaded).

An attribute that cannot be stored as plain data (a lambda schedule, a reflex without ``get_params``) is
written SB3's way, as a cloudpickled entry, with a warning at save time. :func:`read_model_file` refuses
every pickled entry, naming it, unless the caller passes ``allow_pickle=True`` (only for files you trust:
unpickling runs code) or replaces the entry with ``custom_objects={name: value}``.

Saving is atomic: the archive is written to a temporary file in the destination folder, flushed, fsynced
and renamed over the destination, so a crash or a full disk mid-save leaves the previous file intact.
A save killed with SIGKILL cannot remove its temporary file (``.<name>.<12 hex digits>.tmp``): the next save
of the same target removes those older than :data:`STALE_TEMPORARY_SECONDS` (60 s).

Format versions: 1 is the current one. A file without ``sb3_cq_format.json`` but with SB3's layout is read
as version 0 (SB3's generic pickled format): it is refused with the command that converts it, or loaded
with ``allow_pickle=True``. A file of a newer version is refused with a message to upgrade sb3-cq.
"""

from __future__ import annotations

import base64
import collections
import contextlib
import hashlib
import importlib
import io
import json
import os
import pathlib
import pickle
import re
import secrets
import time
import warnings
import zipfile
import zlib
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th

from sb3_cq.learners import BIT_GENERATORS as _ALLOWED_BIT_GENERATORS

__all__ = [
    "FORMAT_ENTRY",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "SCHEDULE_CLASSES",
    "TRUSTED_PACKAGES",
    "CorruptModelFileError",
    "ModelFile",
    "ModelFileError",
    "SpaceMismatchError",
    "UnsafeEntryError",
    "UnsupportedFormatVersionError",
    "WrongFormatError",
    "check_spaces_match",
    "check_tensor_storage",
    "decode_value",
    "describe_import_policy",
    "encode_value",
    "read_model_file",
    "register_safe_class",
    "write_model_file",
]

FORMAT_NAME = "sb3-cq"
FORMAT_VERSION = 1
FORMAT_ENTRY = "sb3_cq_format.json"
DATA_ENTRY = "data"
SB3_VERSION_ENTRY = "_stable_baselines3_version"
SYSTEM_INFO_ENTRY = "system_info.txt"
PYTORCH_VARIABLES_ENTRY = "pytorch_variables.pth"

TAG = ":sb3_cq:"
PICKLE_TAG = ":serialized:"  # SB3's key for a cloudpickled, base64-encoded entry

TRUSTED_PACKAGES: tuple[str, ...] = ("sb3_cq", "wallfollow")
# [s] a save removes the temporary files of the same target older than this (left by a killed save)
STALE_TEMPORARY_SECONDS = 60.0
MAX_UNCOMPRESSED_BYTES = 8 * 2**30  # [bytes] refuse files that would inflate to more (raise it for huge maps)
# [bytes] the most each small entry may inflate to (the map's tensors, in policy.pth, have only the total
# limit above): the JSON ``data`` of a model is a few KB, its parsed form a few times more
MAX_ENTRY_BYTES: dict[str, int] = {
    "data": 4 * 2**20,
    "sb3_cq_format.json": 2**20,
    "_stable_baselines3_version": 2**10,
    "system_info.txt": 2**20,
    "pytorch_variables.pth": 2**20,
}
MAX_OTHER_ENTRY_BYTES = 2**20  # [bytes] any other entry that is not a .pth tensor entry
MAX_NESTING = 32  # levels of JSON arrays/objects in ``data`` (a model's own are at most 6 deep)
MAX_DATA_VALUES = 2**17  # JSON values in ``data`` (a model's own: ~10 per episode of the stats window)

# name -> attribute names (equal to the constructor's keyword arguments)
SCHEDULE_CLASSES: dict[str, tuple[str, ...]] = {
    "stable_baselines3.common.utils:FloatSchedule": ("value_schedule",),
    "stable_baselines3.common.utils:ConstantSchedule": ("val",),
    "stable_baselines3.common.utils:LinearSchedule": ("start", "end", "end_fraction"),
    "rl_zoo3.utils:SimpleLinearSchedule": ("initial_value",),
}

_ALLOWED_DTYPES = frozenset(
    ("bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "uint64", "float16", "float32")
).union(("float64",))
_MODULE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
_QUALNAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

_registered_classes: dict[str, type] = {}


# ----------------------------------------------------------------------------------------------- errors
class ModelFileError(ValueError):
    """Base class of every error raised while reading a model file; the file and the model are unchanged."""


class CorruptModelFileError(ModelFileError):
    """The file is truncated or corrupted (not a readable zip, a checksum mismatch, unreadable JSON)."""


class WrongFormatError(ModelFileError):
    """The file is readable but is not an sb3-cq (or SB3) model file."""


class UnsupportedFormatVersionError(ModelFileError):
    """The file was written in a format version this sb3-cq cannot read."""


class UnsafeEntryError(ModelFileError):
    """The file holds an entry that would run code on load (a pickle, or a class outside the allowlist)."""


class SpaceMismatchError(ModelFileError):
    """The model's observation or action space differs from the environment's."""


class _NotPlainData(TypeError):
    """Internal: a value that cannot be written as plain data."""


# ---------------------------------------------------------------------------------------- import policy
def _class_name(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def register_safe_class(cls: type) -> type:
    """Allow ``read_model_file`` to rebuild instances of ``cls`` (e.g. your own reflex class).

    The class must be importable by name (a module-level class) and, for object entries, rebuild itself
    as ``cls(**obj.get_params())`` from plain JSON values. Usable as a decorator. Registration lasts for
    this process: import and register the class before loading a model that uses it.

    :param cls: the class to allow
    :return: ``cls``, unchanged
    """
    if not isinstance(cls, type):
        raise TypeError(f"register_safe_class() takes a class, got {cls!r}")
    if not _QUALNAME.match(cls.__qualname__):
        raise ValueError(
            f"{cls.__qualname__!r} is not a module-level class: it cannot be named in a model file"
        )
    _registered_classes[_class_name(cls)] = cls
    return cls


def describe_import_policy() -> str:
    """Say exactly what ``read_model_file`` may import, as printed in the README."""
    registered = ", ".join(sorted(_registered_classes)) or "none"
    return (
        f"modules inside the packages {', '.join(TRUSTED_PACKAGES)}"
        " (classes defined in the named module only);"
        f" the schedule classes {', '.join(SCHEDULE_CLASSES)}; classes registered with"
        f" register_safe_class() ({registered}). Nothing else."
    )


def _resolve_class(name: Any, where: str, *, need_get_params: bool) -> type:
    """Import the class ``module:qualname`` if the import policy allows it, else raise UnsafeEntryError."""
    if not isinstance(name, str) or name.count(":") != 1:
        raise CorruptModelFileError(f"entry {where}: class name {name!r} is not of the form 'module:Class'")
    if name in _registered_classes:
        return _registered_classes[name]
    module_name, qualname = name.split(":")
    dunder = any(part.startswith("__") for part in (*module_name.split("."), qualname))
    if not _MODULE_NAME.match(module_name) or not _QUALNAME.match(qualname) or dunder:
        raise UnsafeEntryError(f"entry {where}: {name!r} is not a plain module-level class name; refused")
    if name not in SCHEDULE_CLASSES and module_name.split(".")[0] not in TRUSTED_PACKAGES:
        raise UnsafeEntryError(
            f"entry {where}: class {name!r} is outside what load may import ({describe_import_policy()})."
            f" If you trust it, import it and call sb3_cq.serialization.register_safe_class(cls) first."
        )
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise WrongFormatError(f"entry {where}: cannot import module {module_name!r} ({error})") from error
    cls = getattr(module, qualname, None)
    if not isinstance(cls, type) or cls.__module__ != module_name:
        raise UnsafeEntryError(
            f"entry {where}: {name!r} is not a class defined in module {module_name!r}; refused"
        )
    if need_get_params and not callable(getattr(cls, "get_params", None)):
        raise UnsafeEntryError(f"entry {where}: class {name!r} has no get_params(); refused")
    return cls


# ----------------------------------------------------------------------------------------------- encode
def _tagged(kind: str, original: Any, **fields: Any) -> dict[str, Any]:
    return {TAG: kind, ":type:": str(type(original)), **fields}


def _encode_array(array: np.ndarray) -> dict[str, Any]:
    if array.dtype.name not in _ALLOWED_DTYPES:
        raise _NotPlainData(f"numpy dtype {array.dtype} is not plain data")
    return _tagged(
        "ndarray", array, dtype=array.dtype.name, shape=list(array.shape), data=array.ravel().tolist()
    )


def _encode_rng(rng: np.random.Generator | np.random.RandomState) -> dict[str, Any]:
    bit_generator = rng.bit_generator if isinstance(rng, np.random.Generator) else rng._bit_generator
    kind = "generator" if isinstance(rng, np.random.Generator) else "random_state"
    return _tagged(kind, rng, state=encode_value(bit_generator.state))


def _encode_space(space: gym.spaces.Space) -> dict[str, Any]:
    spaces = gym.spaces
    rng = None if space._np_random is None else _encode_rng(space._np_random)
    if type(space) is spaces.Box:
        fields = {
            "low": _encode_array(space.low),
            "high": _encode_array(space.high),
            "dtype": space.dtype.name,
        }
    elif type(space) is spaces.Discrete:
        fields = {"n": int(space.n), "start": int(space.start)}
    elif type(space) is spaces.MultiDiscrete:
        fields = {
            "nvec": _encode_array(space.nvec),
            "start": _encode_array(space.start),
            "dtype": space.dtype.name,
        }
    elif type(space) is spaces.MultiBinary:
        fields = {"n": encode_value(space.n)}
    elif type(space) is spaces.Tuple:
        fields = {"spaces": [_encode_space(s) for s in space.spaces]}
    elif type(space) is spaces.Dict:
        fields = {"spaces": [[key, _encode_space(s)] for key, s in space.spaces.items()]}
    else:
        raise _NotPlainData(f"space {space!r} is not a standard gymnasium space")
    return _tagged("space", space, space=type(space).__name__, rng=rng, **fields)


def _encode_object(value: Any) -> dict[str, Any]:
    """Schedules by their attributes; objects with get_params() by class name and parameters."""
    cls = type(value)
    name = _class_name(cls)
    if name in SCHEDULE_CLASSES:
        params = {attr: encode_value(getattr(value, attr)) for attr in SCHEDULE_CLASSES[name]}
        return _tagged("object", value, cls=name, params=params)
    get_params = getattr(value, "get_params", None)
    if callable(get_params) and _QUALNAME.match(cls.__qualname__):
        params = get_params()
        try:
            json.dumps(params, allow_nan=True)
        except (TypeError, ValueError) as error:
            raise _NotPlainData(f"{name}.get_params() is not plain JSON: {error}") from error
        if not isinstance(params, dict):
            raise _NotPlainData(f"{name}.get_params() returned {type(params).__name__}, not a dict")
        return _tagged("object", value, cls=name, params=params)
    raise _NotPlainData(f"{cls.__name__} is not plain data")


def encode_value(value: Any) -> Any:  # noqa: C901
    """Encode ``value`` as JSON-compatible plain data, or raise TypeError if it cannot be.

    :param value: a JSON value, numpy array or scalar, tuple, list, dict, set, deque, gymnasium space,
        numpy random generator, SB3 schedule, an object with ``get_params()`` or a class
    :return: the JSON-compatible encoding, decoded by :func:`decode_value`
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)) and type(value) in (int, float):
        return value
    if isinstance(value, np.generic):
        if value.dtype.name not in _ALLOWED_DTYPES:
            raise _NotPlainData(f"numpy scalar of dtype {value.dtype} is not plain data")
        return _tagged("scalar", value, dtype=value.dtype.name, value=value.item())
    if isinstance(value, np.ndarray):
        return _encode_array(value)
    if isinstance(value, th.Tensor):
        return _tagged("tensor", value, array=_encode_array(value.detach().cpu().numpy()))
    if isinstance(value, list):
        return [encode_value(item) for item in value]
    if isinstance(value, tuple) and type(value) is tuple:
        return _tagged("tuple", value, items=[encode_value(item) for item in value])
    if isinstance(value, collections.deque):
        return _tagged("deque", value, maxlen=value.maxlen, items=[encode_value(item) for item in value])
    if isinstance(value, (set, frozenset)):
        items = sorted(
            (encode_value(item) for item in value), key=lambda item: json.dumps(item, sort_keys=True)
        )
        return _tagged("frozenset" if isinstance(value, frozenset) else "set", value, items=items)
    if isinstance(value, dict) and type(value) is dict:
        if all(isinstance(key, str) and not key.startswith(":") for key in value):
            return {key: encode_value(item) for key, item in value.items()}
        return _tagged("dict", value, items=[[encode_value(k), encode_value(v)] for k, v in value.items()])
    if isinstance(value, (np.random.Generator, np.random.RandomState)):
        return _encode_rng(value)
    if isinstance(value, gym.spaces.Space):
        return _encode_space(value)
    if isinstance(value, type):
        if not _QUALNAME.match(value.__qualname__):
            raise _NotPlainData(f"class {value!r} is not module-level")
        return _tagged("class", value, cls=_class_name(value))
    return _encode_object(value)


def _encode_entry(key: str, value: Any) -> Any:
    """Plain data, or SB3's cloudpickled entry (refused by default on load) with a warning."""
    try:
        return encode_value(value)
    except TypeError as error:
        import cloudpickle

        warnings.warn(
            f"model attribute {key!r} ({type(value).__name__}) cannot be saved as plain data ({error}); it is"
            " saved as a pickled entry, which load() refuses unless allow_pickle=True or"
            f" custom_objects={{{key!r}: ...}} is given",
            UserWarning,
            stacklevel=3,
        )
        return {":type:": str(type(value)), PICKLE_TAG: base64.b64encode(cloudpickle.dumps(value)).decode()}


# ----------------------------------------------------------------------------------------------- decode
@dataclass
class _DecodeContext:
    allow_pickle: bool


def _decode_array(obj: Any, where: str) -> np.ndarray:
    if not isinstance(obj, dict) or obj.get(TAG) != "ndarray":
        raise CorruptModelFileError(f"entry {where}: expected an array")
    dtype = obj.get("dtype")
    if dtype not in _ALLOWED_DTYPES:
        raise CorruptModelFileError(f"entry {where}: dtype {dtype!r} is not allowed")
    try:
        shape = tuple(int(n) for n in obj["shape"])
        return np.asarray(obj["data"], dtype=dtype).reshape(shape)
    except (KeyError, TypeError, ValueError, OverflowError) as error:
        raise CorruptModelFileError(f"entry {where}: malformed array ({error})") from error


def _decode_rng(obj: dict[str, Any], where: str, ctx: _DecodeContext) -> Any:
    state = decode_value(obj.get("state"), ctx, f"{where}.state")
    name = state.get("bit_generator") if isinstance(state, dict) else None
    if name not in _ALLOWED_BIT_GENERATORS:
        raise CorruptModelFileError(f"entry {where}: unknown bit generator {name!r}")
    bit_generator = getattr(np.random, name)()
    try:
        bit_generator.state = state
    except (TypeError, ValueError, KeyError) as error:
        raise CorruptModelFileError(f"entry {where}: malformed random state ({error})") from error
    if obj[TAG] == "generator":
        return np.random.Generator(bit_generator)
    return np.random.RandomState(bit_generator)


def _decode_space(obj: dict[str, Any], where: str, ctx: _DecodeContext) -> gym.spaces.Space:
    spaces = gym.spaces
    kind = obj.get("space")
    try:
        if kind == "Box":
            space: gym.spaces.Space = spaces.Box(
                low=_decode_array(obj["low"], where),
                high=_decode_array(obj["high"], where),
                dtype=obj["dtype"],
            )
        elif kind == "Discrete":
            space = spaces.Discrete(int(obj["n"]), start=int(obj["start"]))
        elif kind == "MultiDiscrete":
            space = spaces.MultiDiscrete(
                _decode_array(obj["nvec"], where),
                dtype=obj["dtype"],
                start=_decode_array(obj["start"], where),
            )
        elif kind == "MultiBinary":
            space = spaces.MultiBinary(decode_value(obj["n"], ctx, where))
        elif kind == "Tuple":
            space = spaces.Tuple(
                [_decode_space(s, f"{where}[{i}]", ctx) for i, s in enumerate(obj["spaces"])]
            )
        elif kind == "Dict":
            space = spaces.Dict({k: _decode_space(s, f"{where}[{k!r}]", ctx) for k, s in obj["spaces"]})
        else:
            raise CorruptModelFileError(f"entry {where}: unknown space type {kind!r}")
    except (KeyError, TypeError, ValueError, AssertionError) as error:
        if isinstance(error, ModelFileError):
            raise
        raise CorruptModelFileError(f"entry {where}: malformed {kind} space ({error})") from error
    if obj.get("rng") is not None:
        space._np_random = _decode_rng(obj["rng"], f"{where}.rng", ctx)
    return space


def _decode_object(obj: dict[str, Any], where: str, ctx: _DecodeContext) -> Any:
    name = obj.get("cls")
    params = obj.get("params")
    if not isinstance(params, dict):
        raise CorruptModelFileError(f"entry {where}: object parameters are not a dict")
    if name in SCHEDULE_CLASSES:
        if set(params) != set(SCHEDULE_CLASSES[name]):
            raise CorruptModelFileError(f"entry {where}: schedule {name} needs {SCHEDULE_CLASSES[name]}")
        cls = _resolve_class(name, where, need_get_params=False)
        return cls(**{key: decode_value(value, ctx, f"{where}.{key}") for key, value in params.items()})
    cls = _resolve_class(name, where, need_get_params=True)
    try:
        return cls(**params)
    except (TypeError, ValueError) as error:
        raise WrongFormatError(
            f"entry {where}: {name}(**{params}) failed ({error}): the file was probably written with another"
            f" version of {name.split(':')[0]}; replace the entry with custom_objects={{name: value}}"
        ) from error


def _decode_tagged(obj: dict[str, Any], where: str, ctx: _DecodeContext) -> Any:
    kind = obj[TAG]
    try:
        if kind == "ndarray":
            return _decode_array(obj, where)
        if kind == "scalar":
            if obj["dtype"] not in _ALLOWED_DTYPES:
                raise CorruptModelFileError(f"entry {where}: dtype {obj['dtype']!r} is not allowed")
            return np.dtype(obj["dtype"]).type(obj["value"])
        if kind == "tensor":
            return th.from_numpy(_decode_array(obj["array"], where).copy())
        if kind == "tuple":
            return tuple(decode_value(item, ctx, f"{where}[{i}]") for i, item in enumerate(obj["items"]))
        if kind == "deque":
            items = [decode_value(item, ctx, f"{where}[{i}]") for i, item in enumerate(obj["items"])]
            return collections.deque(items, maxlen=obj["maxlen"])
        if kind in ("set", "frozenset"):
            items = [decode_value(item, ctx, f"{where}[{i}]") for i, item in enumerate(obj["items"])]
            return set(items) if kind == "set" else frozenset(items)
        if kind == "dict":
            return {
                decode_value(k, ctx, f"{where}[{i}].key"): decode_value(v, ctx, f"{where}[{k!r}]")
                for i, (k, v) in enumerate(obj["items"])
            }
        if kind in ("generator", "random_state"):
            return _decode_rng(obj, where, ctx)
        if kind == "space":
            return _decode_space(obj, where, ctx)
        if kind == "class":
            return _resolve_class(obj.get("cls"), where, need_get_params=False)
        if kind == "object":
            return _decode_object(obj, where, ctx)
    except (KeyError, TypeError, ValueError, OverflowError) as error:
        if isinstance(error, ModelFileError):
            raise
        raise CorruptModelFileError(f"entry {where}: malformed {kind} ({error})") from error
    raise UnsupportedFormatVersionError(
        f"entry {where}: unknown kind {kind!r}; the file may come from a newer sb3-cq: upgrade sb3-cq"
    )


def decode_value(obj: Any, ctx: _DecodeContext | None = None, where: str = "data") -> Any:
    """Decode what :func:`encode_value` wrote; refuse pickled entries unless ``ctx.allow_pickle``.

    :param obj: the JSON-decoded value
    :param ctx: decoding options (default: no pickles)
    :param where: the entry's name, used in error messages
    :return: the decoded value
    """
    ctx = ctx or _DecodeContext(allow_pickle=False)
    if isinstance(obj, list):
        return [decode_value(item, ctx, f"{where}[{i}]") for i, item in enumerate(obj)]
    if not isinstance(obj, dict):
        return obj
    if PICKLE_TAG in obj:
        if not ctx.allow_pickle:
            raise UnsafeEntryError(
                f"entry {where} is a pickled object ({obj.get(':type:', 'unknown type')}): loading it"
                " would run code from the file. Refused. Pass allow_pickle=True only if you trust the"
                " file, or replace the entry with custom_objects={name: value}."
            )
        import cloudpickle

        try:
            return cloudpickle.loads(base64.b64decode(obj[PICKLE_TAG].encode()))
        except Exception as error:
            raise CorruptModelFileError(f"entry {where}: cannot unpickle ({error})") from error
    if TAG in obj:
        return _decode_tagged(obj, where, ctx)
    odd = [key for key in obj if key.startswith(":")]
    if odd:
        raise WrongFormatError(f"entry {where}: unknown special keys {odd}")
    return {key: decode_value(value, ctx, f"{where}[{key!r}]") for key, value in obj.items()}


# ------------------------------------------------------------------------------------------------ write
def _resolve_path(path: str | os.PathLike[str]) -> pathlib.Path:
    """SB3's rule: a path without suffix gets ``.zip``."""
    path = pathlib.Path(path)
    return path.with_name(path.name + ".zip") if path.suffix == "" else path


def _tensor_bytes(obj: Any) -> bytes:
    buffer = io.BytesIO()
    th.save(obj, buffer)
    return buffer.getvalue()


def _system_info() -> str:
    from stable_baselines3.common.utils import get_system_info

    return get_system_info(print_info=False)[1]


def _write_archive(file: Any, entries: dict[str, bytes]) -> None:
    manifest = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "sha256": {name: hashlib.sha256(blob).hexdigest() for name, blob in entries.items()},
    }
    with zipfile.ZipFile(file, mode="w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, blob in entries.items():
            archive.writestr(name, blob)
        archive.writestr(FORMAT_ENTRY, json.dumps(manifest, indent=2))


def _temporary_pattern(target: pathlib.Path) -> re.Pattern[str]:
    # the exact names _create_temporary gives: ".<name>.<12 hex digits>.tmp"
    return re.compile(rf"\.{re.escape(target.name)}\.[0-9a-f]{{12}}\.tmp")


def _remove_stale_temporaries(target: pathlib.Path) -> list[str]:
    """Remove the temporary files an interrupted save of ``target`` left (a kill -9 mid-save).

    Only regular files (not links) next to ``target`` whose name matches the exact temporary pattern for
    ``target`` and that were last modified more than STALE_TEMPORARY_SECONDS ago: a save still in progress
    in another process writes its temporary within seconds. Failures to remove are ignored.

    :return: the names removed
    """
    pattern = _temporary_pattern(target)
    now = time.time()
    removed = []
    try:
        with os.scandir(target.parent) as scan:
            candidates = [entry for entry in scan if pattern.fullmatch(entry.name)]
    except OSError:
        return removed
    for entry in candidates:
        with contextlib.suppress(OSError):
            if entry.is_file(follow_symlinks=False) and now - entry.stat(follow_symlinks=False).st_mtime > (
                STALE_TEMPORARY_SECONDS
            ):
                os.unlink(entry.path)
                removed.append(entry.name)
    return removed


def _create_temporary(target: pathlib.Path) -> tuple[int, str]:
    """A new file next to ``target``, with the permissions an ordinary ``open()`` would give (umask)."""
    for _ in range(100):
        name = str(target.parent / f".{target.name}.{secrets.token_hex(6)}.tmp")
        try:
            flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
            return os.open(name, flags, 0o666), name
        except FileExistsError:
            continue
    raise FileExistsError(f"cannot create a temporary file next to {target}")


def write_model_file(
    path: str | os.PathLike[str] | io.BufferedIOBase,
    data: dict[str, Any],
    params: dict[str, dict[str, th.Tensor]],
    pytorch_variables: dict[str, Any] | None = None,
) -> None:
    """Write a model file atomically.

    The temporary files of earlier saves of the same destination that were killed (``kill -9``) are
    removed first: only names of the exact form ``.<name>.<12 hex digits>.tmp``, regular files last
    modified more than STALE_TEMPORARY_SECONDS (60 s) ago.

    :param path: destination (``.zip`` is appended when it has no suffix, as in SB3), or a writable binary
        file object (written directly: atomicity is then the caller's business)
    :param data: the model's attributes; each is stored as plain data, or pickled with a warning
    :param params: state dicts of plain tensors, one ``<name>.pth`` entry each
    :param pytorch_variables: other tensors, the ``pytorch_variables.pth`` entry
    """
    import stable_baselines3

    entries = {DATA_ENTRY: json.dumps({k: _encode_entry(k, v) for k, v in data.items()}, indent=4).encode()}
    for name, state_dict in params.items():
        entries[f"{name}.pth"] = _tensor_bytes(state_dict)
    entries[PYTORCH_VARIABLES_ENTRY] = _tensor_bytes(pytorch_variables or {})
    entries[SB3_VERSION_ENTRY] = stable_baselines3.__version__.encode()
    entries[SYSTEM_INFO_ENTRY] = _system_info().encode()

    if isinstance(path, io.IOBase):
        _write_archive(path, entries)
        return
    target = _resolve_path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    mode = target.stat().st_mode & 0o777 if target.exists() else None  # keep an existing file's mode
    _remove_stale_temporaries(target)
    fd, tmp_name = _create_temporary(target)
    try:
        with os.fdopen(fd, "wb") as file:
            _write_archive(file, entries)
            file.flush()
            os.fsync(file.fileno())
        if mode is not None:
            os.chmod(tmp_name, mode)
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp_name)
        raise
    with contextlib.suppress(OSError):  # make the rename itself durable (POSIX)
        dir_fd = os.open(target.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)


# ------------------------------------------------------------------------------------------------- read
@dataclass
class ModelFile:
    """What :func:`read_model_file` returns: decoded attributes, state dicts and the format version."""

    data: dict[str, Any]
    params: dict[str, Any]
    pytorch_variables: dict[str, Any]
    version: int
    system_info: str = ""


def _read_bytes(path: str | os.PathLike[str] | io.BufferedIOBase) -> tuple[bytes, str]:
    if isinstance(path, io.IOBase):
        return path.read(), repr(path)
    target = pathlib.Path(path)
    if not target.exists() and target.suffix == "":
        target = _resolve_path(target)
    if not target.is_file():
        raise FileNotFoundError(f"no model file at {str(path)!r} (nor {str(_resolve_path(path))!r})")
    return target.read_bytes(), str(target)


def _entry_limit(name: str) -> int:
    if name in MAX_ENTRY_BYTES:
        return MAX_ENTRY_BYTES[name]
    return MAX_UNCOMPRESSED_BYTES if name.endswith(".pth") else MAX_OTHER_ENTRY_BYTES


def _read_entries(blob: bytes, label: str) -> dict[str, bytes]:
    """Every entry, inflated, after checking each entry's declared size against its limit.

    zipfile never inflates an entry past its declared size (``ZipInfo.file_size``), and each entry is read
    with a bounded read on top: the memory used is bounded by the declared sizes, which are checked first.
    """
    try:
        with zipfile.ZipFile(io.BytesIO(blob)) as archive:
            infos = archive.infolist()
            declared = sum(info.file_size for info in infos)
            if declared > MAX_UNCOMPRESSED_BYTES:
                raise CorruptModelFileError(
                    f"{label} declares {declared:,} bytes of content, more than the limit"
                    f" sb3_cq.serialization.MAX_UNCOMPRESSED_BYTES = {MAX_UNCOMPRESSED_BYTES:,} (a zip bomb?)"
                )
            for info in infos:
                limit = _entry_limit(info.filename)
                if info.file_size > limit:
                    raise CorruptModelFileError(
                        f"{label}: entry {info.filename!r} declares {info.file_size:,} bytes, more than the"
                        f" {limit:,} bytes allowed for it (sb3_cq.serialization.MAX_ENTRY_BYTES; a zip bomb?)"
                    )
            entries = {}
            for info in infos:
                with archive.open(info) as member:
                    content = member.read(info.file_size + 1)
                if len(content) != info.file_size:
                    raise CorruptModelFileError(
                        f"{label}: entry {info.filename!r} inflates to {len(content):,} bytes, not the"
                        f" {info.file_size:,} it declares"
                    )
                entries[info.filename] = content
            return entries
    except ModelFileError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, NotImplementedError) as error:
        if blob[:2] != b"PK":
            raise WrongFormatError(f"{label} is not a model file (not a zip archive)") from error
        raise CorruptModelFileError(f"{label} is truncated or corrupted: {error}") from error


def _check_manifest(entries: dict[str, bytes], label: str) -> int:
    """Return the file's format version after checking the name and every entry's SHA-256."""
    if FORMAT_ENTRY not in entries:
        if DATA_ENTRY in entries and SB3_VERSION_ENTRY in entries:
            return 0
        raise WrongFormatError(
            f"{label} is a zip archive but not a model file (no {FORMAT_ENTRY!r}, no {DATA_ENTRY!r})"
        )
    try:
        manifest = json.loads(entries[FORMAT_ENTRY])
        name, version, checksums = manifest["format"], manifest["version"], manifest["sha256"]
    except (ValueError, KeyError, TypeError, RecursionError) as error:
        raise CorruptModelFileError(f"{label}: {FORMAT_ENTRY} is unreadable ({error!r})") from error
    if name != FORMAT_NAME:
        raise WrongFormatError(f"{label} is a {name!r} file, not an {FORMAT_NAME!r} model file")
    if not isinstance(version, int) or version > FORMAT_VERSION:
        raise UnsupportedFormatVersionError(
            f"{label} has format version {version!r}; this sb3-cq reads versions 0 to {FORMAT_VERSION}:"
            " upgrade sb3-cq to load it"
        )
    if not (
        isinstance(checksums, dict)
        and all(isinstance(d, str) and re.fullmatch(r"[0-9a-f]{64}", d) for d in checksums.values())
    ):
        raise CorruptModelFileError(
            f"{label}: {FORMAT_ENTRY}'s 'sha256' must map every entry's name to its SHA-256 as 64 hex"
            f" digits, got {str(checksums)[:100]}"
        )
    missing = sorted(set(checksums) - set(entries))
    if missing:
        raise CorruptModelFileError(f"{label} is truncated: entries {missing} are missing")
    unlisted = sorted(set(entries) - set(checksums) - {FORMAT_ENTRY})
    if unlisted:
        raise CorruptModelFileError(f"{label}: entries {unlisted} are not listed in {FORMAT_ENTRY}")
    for entry, digest in checksums.items():
        if hashlib.sha256(entries[entry]).hexdigest() != digest:
            raise CorruptModelFileError(f"{label} is corrupted: entry {entry!r} fails its SHA-256 check")
    return version


def check_tensor_storage(tensor: Any, where: str) -> None:
    """Refuse a tensor that is not a plain strided CPU tensor holding its own data.

    A tensor whose storage is smaller than its logical size (stride 0, as from ``expand``, or overlapping
    strides) costs nothing in a file but its full logical size once copied: a 4 KB file could ask for
    gigabytes. Checked before anything copies or converts the tensor.

    :raises CorruptModelFileError: naming ``where``
    """
    if not isinstance(tensor, th.Tensor):
        raise CorruptModelFileError(f"{where}: expected a tensor, got {type(tensor).__name__}")
    if tensor.layout != th.strided or tensor.is_quantized or tensor.device.type != "cpu":
        raise CorruptModelFileError(
            f"{where}: expected a plain (strided, CPU) tensor, got layout {tensor.layout} on {tensor.device}"
        )
    logical = tensor.numel() * tensor.element_size()
    stored = tensor.untyped_storage().nbytes()
    if logical > stored:
        raise CorruptModelFileError(
            f"{where}: a tensor of shape {tuple(tensor.shape)} ({logical:,} bytes) over a storage of"
            f" {stored:,} bytes (stride 0 or overlapping strides): expected a tensor holding its own data"
        )


def _check_tensors(obj: Any, where: str, depth: int = 0) -> None:
    if depth > MAX_NESTING:
        raise CorruptModelFileError(f"{where} is nested more than {MAX_NESTING} levels deep")
    if isinstance(obj, th.Tensor):
        check_tensor_storage(obj, where)
    elif isinstance(obj, dict):
        for key, value in obj.items():
            _check_tensors(value, f"{where}[{key!r}]", depth + 1)
    elif isinstance(obj, (list, tuple)):
        for i, value in enumerate(obj):
            _check_tensors(value, f"{where}[{i}]", depth + 1)


def _check_torch_archive(blob: bytes, entry: str, label: str) -> None:
    """A ``.pth`` entry must be torch's zip format with uncompressed records, as ``torch.save`` writes it.

    torch's reader would inflate compressed records (a zip bomb inside the entry) and its legacy format
    allocates the storage sizes its pickle claims; uncompressed records are at most the entry's own size.
    """
    try:
        with zipfile.ZipFile(io.BytesIO(blob)) as inner:
            infos = inner.infolist()
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as error:
        raise CorruptModelFileError(
            f"{label}: entry {entry!r} is not in torch's zip format (what torch.save writes): {error}"
        ) from error
    for info in infos:
        if info.compress_type != zipfile.ZIP_STORED or info.file_size > len(blob):
            raise CorruptModelFileError(
                f"{label}: entry {entry!r}: record {info.filename!r} is compressed or larger than the entry;"
                " expected torch's uncompressed records"
            )


def _load_tensors(blob: bytes, entry: str, label: str, device: th.device | str) -> Any:
    _check_torch_archive(blob, entry, label)
    try:
        tensors = th.load(io.BytesIO(blob), map_location=device, weights_only=True)
    except pickle.UnpicklingError as error:
        if "weights_only" in str(error) or "Weights only" in str(error):
            raise UnsafeEntryError(
                f"{label}: entry {entry!r} holds objects other than tensors and plain containers; loading it"
                f" would run code from the file. Refused. ({str(error).splitlines()[0]})"
            ) from error
        raise CorruptModelFileError(f"{label}: entry {entry!r} is corrupted ({error})") from error
    except Exception as error:  # torch's reader raises many kinds on a damaged entry
        raise CorruptModelFileError(f"{label}: entry {entry!r} is corrupted ({error!r})") from error
    _check_tensors(tensors, f"{label}: entry {entry!r}")
    return tensors


def _check_nesting(raw: Any, label: str) -> None:
    """Refuse JSON nested deeper than MAX_NESTING or holding more than MAX_DATA_VALUES values (iteratively:
    no recursion on hostile input)."""
    stack = [(raw, 0)]
    count = 0
    while stack:
        value, depth = stack.pop()
        if depth > MAX_NESTING:
            raise CorruptModelFileError(
                f"{label}: entry 'data' is nested more than {MAX_NESTING} levels deep"
                " (sb3_cq.serialization.MAX_NESTING)"
            )
        items = value.values() if isinstance(value, dict) else value
        count += len(items)
        if count > MAX_DATA_VALUES:
            raise CorruptModelFileError(
                f"{label}: entry 'data' holds more than {MAX_DATA_VALUES:,} JSON values"
                " (sb3_cq.serialization.MAX_DATA_VALUES)"
            )
        # an empty container needs no visit: it holds nothing and its parent was already checked
        stack.extend((item, depth + 1) for item in items if item and isinstance(item, (dict, list)))


def read_model_file(
    path: str | os.PathLike[str] | io.BufferedIOBase,
    *,
    allow_pickle: bool = False,
    custom_objects: dict[str, Any] | None = None,
    device: th.device | str = "cpu",
) -> ModelFile:
    """Read and check a model file without running code from it.

    :param path: the file (``.zip`` is tried when the path has no suffix), or a readable binary file object
    :param allow_pickle: unpickle pickled entries (runs code from the file: only for files you trust)
    :param custom_objects: values that replace the entries of the same name, which are then not decoded
    :param device: where tensors are put
    :return: the decoded file
    :raises ModelFileError: a subclass saying what is wrong (corrupt, wrong format, version, unsafe entry)
    """
    if custom_objects is not None and not isinstance(custom_objects, dict):
        raise TypeError(f"custom_objects must be a dict or None, got {type(custom_objects).__name__}")
    blob, label = _read_bytes(path)
    entries = _read_entries(blob, label)
    version = _check_manifest(entries, label)
    if DATA_ENTRY not in entries:
        raise WrongFormatError(f"{label} has no {DATA_ENTRY!r} entry")
    try:
        raw = json.loads(entries[DATA_ENTRY].decode())
    except (UnicodeDecodeError, ValueError, RecursionError) as error:
        raise CorruptModelFileError(f"{label}: entry 'data' is not valid JSON ({error!r})") from error
    if not isinstance(raw, dict):
        raise CorruptModelFileError(f"{label}: entry 'data' is not a JSON object")
    _check_nesting(raw, label)
    ctx = _DecodeContext(allow_pickle=allow_pickle)
    custom_objects = custom_objects or {}
    try:
        data = {
            key: custom_objects[key] if key in custom_objects else decode_value(value, ctx, f"data[{key!r}]")
            for key, value in raw.items()
        }
    except UnsafeEntryError as error:
        if version == 0:
            raise UnsupportedFormatVersionError(
                f"{label} was written by SB3's generic save() (sb3-cq format version 0, pickled attributes)."
                f" {error} To convert a file you trust: `ContinuousActionQ.load(path, allow_pickle=True)"
                ".save(new_path)` writes it in the current, pickle-free format."
            ) from error
        raise
    params: dict[str, Any] = {}
    pytorch_variables: dict[str, Any] = {}
    for entry, entry_blob in entries.items():
        if not entry.endswith(".pth"):
            continue
        tensors = _load_tensors(entry_blob, entry, label, device)
        if entry == PYTORCH_VARIABLES_ENTRY:
            pytorch_variables = tensors or {}
        else:
            params[entry[: -len(".pth")]] = tensors
    system_info = entries.get(SYSTEM_INFO_ENTRY, b"").decode(errors="replace")
    return ModelFile(data, params, pytorch_variables, version, system_info)


# ------------------------------------------------------------------------------------------------ spaces
def check_spaces_match(
    saved_observation_space: gym.spaces.Space,
    saved_action_space: gym.spaces.Space,
    observation_space: gym.spaces.Space,
    action_space: gym.spaces.Space,
) -> None:
    """Raise SpaceMismatchError naming the space that differs between a model file and an environment."""
    for which, saved, given in (
        ("observation", saved_observation_space, observation_space),
        ("action", saved_action_space, action_space),
    ):
        if saved != given:
            raise SpaceMismatchError(
                f"the model's {which} space {saved} does not match the environment's {which} space {given}"
            )
