"""Model attributes as plain JSON: tagged objects (``{":sb3_cq:": kind, ...}``) for numpy arrays and scalars,
tensors, tuples, deques, sets, gymnasium spaces, numpy random generators, schedules and ``get_params()``
objects; SB3's cloudpickled entry, refused on read unless allowed, for anything else."""

from __future__ import annotations

import base64
import collections
import json
import warnings
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th

# the bit generators a random state may name: written once, with the learner's state checks
from sb3_cq.learners.td import BIT_GENERATORS as _ALLOWED_BIT_GENERATORS
from sb3_cq.serialization.errors import (
    CorruptModelFileError,
    ModelFileError,
    UnsafeEntryError,
    UnsupportedFormatVersionError,
    WrongFormatError,
    bounded_message,
)
from sb3_cq.serialization.trust import _QUALNAME, SCHEDULE_CLASSES, _class_name, _resolve_class

__all__ = ["decode_value", "encode_value"]

TAG = ":sb3_cq:"
#: The entries that may hold a class without ``get_params()``: SB3's ``policy_class``, which
#: ``ContinuousActionQ.load`` checks to be an ``ITPMPolicy`` before anything calls it. Elsewhere a class
#: tag must name a class with ``get_params()`` (the documented rule: load calls no other class).
CLASS_ENTRIES = frozenset({"data['policy_class']"})
PICKLE_TAG = ":serialized:"  # SB3's key for a cloudpickled, base64-encoded entry

_ALLOWED_DTYPES = frozenset(
    ("bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "uint64", "float16", "float32")
).union(("float64",))


class _NotPlainData(TypeError):
    """Internal: a value that cannot be written as plain data."""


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


def _array_fields(space: gym.spaces.Box | gym.spaces.MultiDiscrete, *names: str) -> dict[str, Any]:
    """A Box's or MultiDiscrete's arrays (in this order, then its dtype), as the file stores them."""
    return {**{name: _encode_array(getattr(space, name)) for name in names}, "dtype": space.dtype.name}


def _encode_space(space: gym.spaces.Space) -> dict[str, Any]:
    spaces = gym.spaces
    rng = None if space._np_random is None else _encode_rng(space._np_random)
    if type(space) is spaces.Box:
        fields = _array_fields(space, "low", "high")
    elif type(space) is spaces.Discrete:
        fields = {"n": int(space.n), "start": int(space.start)}
    elif type(space) is spaces.MultiDiscrete:
        fields = _array_fields(space, "nvec", "start")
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
    call = f"{name}(**{bounded_message(repr(params), 200)})"
    try:
        value = cls(**params)
    except ModelFileError:  # the object names a class itself (GridReflex's base reflex): refused as named
        raise
    except (TypeError, ValueError) as error:
        raise WrongFormatError(
            f"entry {where}: {call} failed ({bounded_message(str(error), 500)}): the file was probably"
            f" written with another version of {str(name).split(':')[0]}; replace the entry with"
            " custom_objects={name: value}"
        ) from error
    # a value object reports its parameters (it is saved, compared and printed through them): a class
    # whose get_params() fails on what it built (an abstract base such as GymReflex) is no such object
    try:
        rebuilt = value.get_params()
    except (AttributeError, TypeError, ValueError, KeyError, RuntimeError) as error:
        raise WrongFormatError(
            f"entry {where}: {call} built an object whose get_params() raises {type(error).__name__}"
            f" ({bounded_message(str(error), 200)}): {name} is not a complete value-object class (an abstract"
            " base?); refused"
        ) from None
    if not isinstance(rebuilt, dict):
        raise WrongFormatError(
            f"entry {where}: {call} built an object whose get_params() returns {type(rebuilt).__name__},"
            " not a dict; refused"
        )
    return value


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
            # a class is called by whatever reads it (a reflex, a schedule): only one with get_params() may
            # stand anywhere but in the policy class's entry, which load checks is an ITPMPolicy first
            return _resolve_class(obj.get("cls"), where, need_get_params=where not in CLASS_ENTRIES)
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
