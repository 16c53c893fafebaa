"""The errors raised while reading a model file: one base class, one subclass per kind of problem."""

from __future__ import annotations

__all__ = [
    "MAX_MESSAGE_CHARS",
    "CorruptModelFileError",
    "ModelFileError",
    "SpaceMismatchError",
    "UnsafeEntryError",
    "UnsupportedFormatVersionError",
    "WrongFormatError",
    "bounded_message",
]


#: The longest message a ModelFileError carries [characters]: a longer one (a hostile file can make a value
#: quoted in a message as long as the file) is cut there, saying how much was cut.
MAX_MESSAGE_CHARS = 2_000


def bounded_message(text: str, limit: int = MAX_MESSAGE_CHARS) -> str:
    """``text`` cut to ``limit`` characters, ending with how many were cut."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text) - limit:,} more characters cut)"


class ModelFileError(ValueError):
    """Base class of every error raised while reading a model file; the file and the model are unchanged.

    Its message is at most :data:`MAX_MESSAGE_CHARS` characters long (plus the note saying what was cut).
    """

    def __init__(self, *args: object) -> None:
        super().__init__(*(bounded_message(arg) if isinstance(arg, str) else arg for arg in args))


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
