"""Shared helpers for the wallfollow tests: small arenas written to a temporary folder."""

from __future__ import annotations

import json
from pathlib import Path


def write_arena(folder: Path, walls, obstacles=(), name: str = "test", **extra) -> Path:
    """Write an arena JSON file and return its path."""
    data = {"name": name, "units": "m", "walls": [list(p) for p in walls], **extra}
    if obstacles:
        data["obstacles"] = [
            {"name": f"o{k}", "kind": "block", "polygon": [list(p) for p in poly]}
            for k, poly in enumerate(obstacles)
        ]
    path = Path(folder) / f"{name}.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def box(x0: float, y0: float, x1: float, y1: float) -> list[tuple[float, float]]:
    """A closed counter-clockwise rectangle."""
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]


CORRIDOR = box(0.0, 0.0, 20.0, 1.6)  # 20 m long, 1.6 m wide: a robot in the middle is 0.8 m from both walls
