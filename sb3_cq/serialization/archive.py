"""The model file's zip layout: SB3's entries plus ``sb3_cq_format.json`` (format name, version, SHA-256 of
every other entry); writing it atomically, reading it back with every size bounded and every entry checked."""

from __future__ import annotations

import hashlib
import io
import json
import os
import pathlib
import re
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import torch as th

from sb3_cq.serialization import limits
from sb3_cq.serialization.atomic import replace_atomically
from sb3_cq.serialization.codec import _DecodeContext, _encode_entry, decode_value
from sb3_cq.serialization.errors import (
    CorruptModelFileError,
    ModelFileError,
    UnsafeEntryError,
    UnsupportedFormatVersionError,
    WrongFormatError,
)
from sb3_cq.serialization.tensors import _load_tensors, _tensor_bytes

__all__ = [
    "FORMAT_ENTRY",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "ModelFile",
    "read_model_file",
    "write_model_file",
]

FORMAT_NAME = "sb3-cq"
FORMAT_VERSION = 1
FORMAT_ENTRY = "sb3_cq_format.json"
DATA_ENTRY = "data"
SB3_VERSION_ENTRY = "_stable_baselines3_version"
SYSTEM_INFO_ENTRY = "system_info.txt"
PYTORCH_VARIABLES_ENTRY = "pytorch_variables.pth"


def _resolve_path(path: str | os.PathLike[str]) -> pathlib.Path:
    """SB3's rule: a path without suffix gets ``.zip``."""
    path = pathlib.Path(path)
    return path.with_name(path.name + ".zip") if path.suffix == "" else path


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
    replace_atomically(target, lambda file: _write_archive(file, entries))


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
    if name in limits.MAX_ENTRY_BYTES:
        return limits.MAX_ENTRY_BYTES[name]
    return limits.MAX_UNCOMPRESSED_BYTES if name.endswith(".pth") else limits.MAX_OTHER_ENTRY_BYTES


def _read_entries(blob: bytes, label: str) -> dict[str, bytes]:
    """Every entry, inflated, after checking each entry's declared size against its limit.

    zipfile never inflates an entry past its declared size (``ZipInfo.file_size``), and each entry is read
    with a bounded read on top: the memory used is bounded by the declared sizes, which are checked first.
    """
    try:
        with zipfile.ZipFile(io.BytesIO(blob)) as archive:
            infos = archive.infolist()
            declared = sum(info.file_size for info in infos)
            if declared > limits.MAX_UNCOMPRESSED_BYTES:
                raise CorruptModelFileError(
                    f"{label} declares {declared:,} bytes of content, more than the limit"
                    " sb3_cq.serialization.MAX_UNCOMPRESSED_BYTES ="
                    f" {limits.MAX_UNCOMPRESSED_BYTES:,} (a zip bomb?)"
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


def _check_nesting(raw: Any, label: str) -> None:
    """Refuse JSON nested deeper than MAX_NESTING or holding more than MAX_DATA_VALUES values (iteratively:
    no recursion on hostile input)."""
    stack = [(raw, 0)]
    count = 0
    while stack:
        value, depth = stack.pop()
        if depth > limits.MAX_NESTING:
            raise CorruptModelFileError(
                f"{label}: entry 'data' is nested more than {limits.MAX_NESTING} levels deep"
                " (sb3_cq.serialization.MAX_NESTING)"
            )
        items = value.values() if isinstance(value, dict) else value
        count += len(items)
        if count > limits.MAX_DATA_VALUES:
            raise CorruptModelFileError(
                f"{label}: entry 'data' holds more than {limits.MAX_DATA_VALUES:,} JSON values"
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
    reserved: Callable[[str], bool] | None = None,
) -> ModelFile:
    """Read and check a model file without running code from it.

    :param path: the file (``.zip`` is tried when the path has no suffix), or a readable binary file object
    :param allow_pickle: unpickle pickled entries (runs code from the file: only for files you trust)
    :param custom_objects: values that replace the entries of the same name, which are then not decoded
    :param device: where tensors are put
    :param reserved: names ``data`` may not hold (the loading class's methods and class attributes): such
        entries are refused with a WrongFormatError before any entry is decoded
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
    shadowing = sorted(key for key in raw if reserved is not None and reserved(key))
    if shadowing:
        raise WrongFormatError(f"{label}: entries {shadowing} would replace methods or class attributes")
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
