"""What a model file may name: the import allowlist, :func:`register_safe_class` and the class resolver."""

from __future__ import annotations

import importlib
import re
from typing import Any

from sb3_cq.serialization.errors import CorruptModelFileError, UnsafeEntryError, WrongFormatError

__all__ = ["SCHEDULE_CLASSES", "TRUSTED_PACKAGES", "describe_import_policy", "register_safe_class"]

TRUSTED_PACKAGES: tuple[str, ...] = ("sb3_cq", "wallfollow")

# name -> attribute names (equal to the constructor's keyword arguments)
SCHEDULE_CLASSES: dict[str, tuple[str, ...]] = {
    "stable_baselines3.common.utils:FloatSchedule": ("value_schedule",),
    "stable_baselines3.common.utils:ConstantSchedule": ("val",),
    "stable_baselines3.common.utils:LinearSchedule": ("start", "end", "end_fraction"),
    "rl_zoo3.utils:SimpleLinearSchedule": ("initial_value",),
}

_MODULE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
_QUALNAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

_registered_classes: dict[str, type] = {}

#: Modules of sb3-cq 0.1.0 that moved when sb3_cq/ was grouped into folders (0.2.0): a model
#: file names its classes ``module:Class`` (the reflex, a wrapper's reflex), and one written before the move
#: names the old module. Only these exact names are translated; the class must then be defined in the new
#: module, as for any other entry.
MOVED_MODULES = {
    "sb3_cq.action_grid": "sb3_cq.wrappers.action_grid",
    "sb3_cq.action_repeat": "sb3_cq.wrappers.action_repeat",
    "sb3_cq.callbacks": "sb3_cq.tools.callbacks",
    "sb3_cq.reflexes": "sb3_cq.reflexes.gym_tasks",
    "sb3_cq.residual": "sb3_cq.wrappers.residual",
    "sb3_cq.reward_scale": "sb3_cq.wrappers.reward_scale",
}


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
    module_name = MOVED_MODULES.get(module_name, module_name)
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
