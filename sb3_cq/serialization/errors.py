"""The errors raised while reading a model file: one base class, one subclass per kind of problem."""

from __future__ import annotations

__all__ = [
    "CorruptModelFileError",
    "ModelFileError",
    "SpaceMismatchError",
    "UnsafeEntryError",
    "UnsupportedFormatVersionError",
    "WrongFormatError",
]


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
