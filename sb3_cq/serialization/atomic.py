"""Atomic file replacement: write a temporary file next to the target, fsync, rename; remove the temporaries a
killed save left (``.<name>.<12 hex digits>.tmp``, older than ``STALE_TEMPORARY_SECONDS``)."""

from __future__ import annotations

import contextlib
import os
import pathlib
import re
import secrets
import time
from collections.abc import Callable
from typing import Any

from sb3_cq.serialization import limits

__all__ = ["replace_atomically"]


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
    removed: list[str] = []
    try:
        with os.scandir(target.parent) as scan:
            candidates = [entry for entry in scan if pattern.fullmatch(entry.name)]
    except OSError:
        return removed
    for entry in candidates:
        with contextlib.suppress(OSError):
            if entry.is_file(follow_symlinks=False) and now - entry.stat(follow_symlinks=False).st_mtime > (
                limits.STALE_TEMPORARY_SECONDS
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


def replace_atomically(target: pathlib.Path, write: Callable[[Any], None]) -> None:
    """Replace ``target`` by what ``write(file)`` writes, or leave it as it was if anything fails.

    :param target: the destination file (its folder is created; an existing file's mode is kept)
    :param write: writes the content to the binary file object it is given
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    mode = target.stat().st_mode & 0o777 if target.exists() else None  # keep an existing file's mode
    _remove_stale_temporaries(target)
    fd, tmp_name = _create_temporary(target)
    try:
        with os.fdopen(fd, "wb") as file:
            write(file)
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
