"""What the command-line tools of ``sb3_cq.tools`` (``python -m sb3_cq.tools.demo``, ``... .watch``) share:
the parser of ``python -m sb3_cq.tools.NAME`` and the check of their whole-number options."""

from __future__ import annotations

import argparse

__all__ = ["require_positive", "tool_parser"]


def tool_parser(name: str, description: str) -> argparse.ArgumentParser:
    """The argument parser of ``python -m sb3_cq.tools.<name>`` (argparse; the usage line names the command).

    :param name: the tool's module in ``sb3_cq.tools`` (``"demo"``, ``"watch"``)
    :param description: what the tool does, shown by ``--help``
    """
    return argparse.ArgumentParser(prog=f"python -m sb3_cq.tools.{name}", description=description)


def require_positive(parser: argparse.ArgumentParser, args: argparse.Namespace, **wording: str) -> None:
    """A usage error (``parser.error``: exit status 2) for the first option given below 1, in the order named.

    :param parser: the tool's parser
    :param args: its parsed arguments
    :param wording: for each option (its ``dest``: ``--n-steps`` is ``n_steps``), what it must be, ending
        the message ``--<option> must be <wording>, got <value>``; an option left at None is not checked
    """
    for dest, must_be in wording.items():
        value = getattr(args, dest)
        if value is not None and value < 1:
            parser.error(f"--{dest.replace('_', '-')} must be {must_be}, got {value}")
