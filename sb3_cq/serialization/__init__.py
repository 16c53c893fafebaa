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

The package, one idea per module: :mod:`~sb3_cq.serialization.errors` (``ModelFileError`` and its kinds),
:mod:`~sb3_cq.serialization.codec` (attributes as tagged JSON), :mod:`~sb3_cq.serialization.tensors`
(the ``.pth`` entries), :mod:`~sb3_cq.serialization.trust` (what a file may name),
:mod:`~sb3_cq.serialization.archive` (the zip layout, manifest and bounded reads),
:mod:`~sb3_cq.serialization.atomic` (atomic replacement, stale temporaries),
:mod:`~sb3_cq.serialization.limits` (the bounds) and :mod:`~sb3_cq.serialization.spaces`.
"""

from __future__ import annotations

import sys
import types
from typing import Any

from sb3_cq.serialization import limits
from sb3_cq.serialization.archive import (
    FORMAT_ENTRY,
    FORMAT_NAME,
    FORMAT_VERSION,
    ModelFile,
    read_model_file,
    write_model_file,
)
from sb3_cq.serialization.codec import decode_value, encode_value
from sb3_cq.serialization.errors import (
    CorruptModelFileError,
    ModelFileError,
    SpaceMismatchError,
    UnsafeEntryError,
    UnsupportedFormatVersionError,
    WrongFormatError,
)
from sb3_cq.serialization.limits import (
    MAX_DATA_VALUES,
    MAX_ENTRY_BYTES,
    MAX_NESTING,
    MAX_OTHER_ENTRY_BYTES,
    MAX_UNCOMPRESSED_BYTES,
    STALE_TEMPORARY_SECONDS,
)
from sb3_cq.serialization.spaces import check_spaces_match
from sb3_cq.serialization.tensors import check_tensor_storage
from sb3_cq.serialization.trust import (
    SCHEDULE_CLASSES,
    TRUSTED_PACKAGES,
    describe_import_policy,
    register_safe_class,
)

__all__ = [
    "FORMAT_ENTRY",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "MAX_DATA_VALUES",
    "MAX_ENTRY_BYTES",
    "MAX_NESTING",
    "MAX_OTHER_ENTRY_BYTES",
    "MAX_UNCOMPRESSED_BYTES",
    "SCHEDULE_CLASSES",
    "STALE_TEMPORARY_SECONDS",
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


class _Package(types.ModuleType):
    """Setting a limit on the package (``sb3_cq.serialization.MAX_UNCOMPRESSED_BYTES = ...``, as before the
    split) sets it in :mod:`~sb3_cq.serialization.limits`, where the readers look it up at call time."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in limits.__all__:
            setattr(limits, name, value)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
