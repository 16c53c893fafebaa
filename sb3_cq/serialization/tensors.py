"""Tensors in ``.pth`` entries: written with ``torch.save``, read with ``torch.load(weights_only=True)`` after
checking the entry's records and every tensor's storage."""

from __future__ import annotations

import io
import pickle
import zipfile
from typing import Any

import torch as th

from sb3_cq.serialization import limits
from sb3_cq.serialization.errors import CorruptModelFileError, UnsafeEntryError

__all__ = ["check_tensor_storage"]


def _tensor_bytes(obj: Any) -> bytes:
    buffer = io.BytesIO()
    th.save(obj, buffer)
    return buffer.getvalue()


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
    if depth > limits.MAX_NESTING:
        raise CorruptModelFileError(f"{where} is nested more than {limits.MAX_NESTING} levels deep")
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
