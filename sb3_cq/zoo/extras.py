"""The optional dependencies the zoo route needs, named by the extra that installs them when missing."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

__all__ = ["check_box2d", "install_hint"]


def install_hint(extra: str) -> str:
    """How to install an extra of sb3-cq (not on a package index: from its checkout)."""
    return f"install the {extra!r} extra: pip install -e '.[{extra}]' in the sb3-cq checkout"


def check_box2d(args: Sequence[str]) -> None:
    """Stop with the ``box2d`` extra's name when ``--env`` is a Box2D task (LunarLander...) and Box2D is
    missing, instead of gymnasium's advice to install ``gymnasium[box2d]``, whose pygame-ce overwrites
    the ``render`` extra's pygame.

    :param args: the zoo script's command line
    :raises SystemExit: naming the extra
    """
    import gymnasium as gym

    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--env", "-e", default=None)
    env_id = parser.parse_known_args(list(args))[0].env
    spec = gym.envs.registry.get(env_id) if env_id else None
    if spec is None or not str(spec.entry_point).startswith("gymnasium.envs.box2d"):
        return
    try:
        import Box2D  # noqa: F401
    except ImportError:
        raise SystemExit(f"{env_id} needs Box2D: {install_hint('box2d')}") from None
