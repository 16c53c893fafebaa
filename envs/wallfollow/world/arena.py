"""Arenas: outer walls and obstacles as polygons [m], read from JSON data files and validated on load.

File format (one JSON object; every key but ``walls`` optional)::

    {
      "name": "room",
      "description": "free text",
      "units": "m",                      # "m", "cm" or "mm": the unit of every coordinate below
      "walls": [[x, y], ..., [x, y]],    # the outer wall, a closed simple polygon (last point = first)
      "obstacles": [                     # solid obstacles inside the walls, closed simple polygons
        {"name": "table 1", "kind": "table", "polygon": [[x, y], ..., [x, y]]}
      ]
    }

Anything else is refused, with an error naming the problem and the file.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from wallfollow.world.geometry import (
    first_self_intersection,
    nearest_distance,
    points_in_polygon,
    polygon_area,
    polygon_segments,
)

UNIT_SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001}  # [m per unit]
TOP_KEYS = frozenset({"name", "description", "units", "walls", "obstacles"})
OBSTACLE_KEYS = frozenset({"name", "kind", "polygon"})
CLOSE_TOL = 1e-9  # [m] first and last point of a polygon must coincide within this


class ArenaError(ValueError):
    """A malformed arena file; the message names the file and the problem."""


@dataclass(frozen=True)
class Obstacle:
    """A solid obstacle: a closed polygon ``(n + 1, 2)`` [m]."""

    name: str
    kind: str
    polygon: np.ndarray


@dataclass(frozen=True)
class Arena:
    """Outer walls and obstacles [m], with every edge as one segment array for the sensor kernels.

    :param name: the arena's name
    :param walls: the outer wall, closed polygon ``(n + 1, 2)`` [m], counter-clockwise
    :param obstacles: solid obstacles inside the walls
    :param source: the file it was read from
    :param description: free text from the file
    """

    name: str
    walls: np.ndarray
    obstacles: tuple[Obstacle, ...] = ()
    source: str = ""
    description: str = ""
    segments: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        segs = [polygon_segments(self.walls)] + [polygon_segments(o.polygon) for o in self.obstacles]
        object.__setattr__(self, "segments", np.ascontiguousarray(np.concatenate(segs), dtype=np.float64))

    @property
    def polygons(self) -> list[np.ndarray]:
        """Every polygon (walls first, then the obstacles) as ``(n + 1, 2)`` arrays [m]."""
        return [self.walls] + [o.polygon for o in self.obstacles]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the walls [m]."""
        return (
            float(self.walls[:, 0].min()),
            float(self.walls[:, 1].min()),
            float(self.walls[:, 0].max()),
            float(self.walls[:, 1].max()),
        )

    def is_free(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Whether points lie inside the walls and outside every obstacle (vectorised)."""
        free = points_in_polygon(np.asarray(x, float), np.asarray(y, float), self.walls)
        for o in self.obstacles:
            free &= ~points_in_polygon(np.asarray(x, float), np.asarray(y, float), o.polygon)
        return free

    def clearance(self, x: float, y: float) -> float:
        """Geometric distance from a point to the nearest wall or obstacle edge [m]."""
        return float(nearest_distance(float(x), float(y), self.segments))

    def to_dict(self) -> dict:
        """The arena as a JSON-able dict in metres (the file format above)."""
        return {
            "name": self.name,
            "description": self.description,
            "units": "m",
            "walls": self.walls.tolist(),
            "obstacles": [
                {"name": o.name, "kind": o.kind, "polygon": o.polygon.tolist()} for o in self.obstacles
            ],
        }


def shipped_arenas() -> list[str]:
    """Names of the arenas shipped with the package (``arena="room"`` etc.)."""
    folder = resources.files("wallfollow") / "arenas"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".json"))


def resolve_arena_path(arena: str | Path) -> Path:
    """A shipped arena name or a path to a JSON file → the file's path."""
    if isinstance(arena, str) and "/" not in arena and "\\" not in arena and not arena.endswith(".json"):
        path = Path(str(resources.files("wallfollow") / "arenas" / f"{arena}.json"))
        if not path.is_file():
            raise ArenaError(
                f"unknown arena {arena!r}: shipped arenas are {shipped_arenas()}; "
                "or pass a path to a JSON file"
            )
        return path
    path = Path(arena)
    if not path.is_file():
        raise ArenaError(f"arena file {str(path)!r} does not exist")
    return path


def _polygon(raw, scale: float, what: str, where: str) -> np.ndarray:
    if not isinstance(raw, list) or len(raw) < 4:
        raise ArenaError(
            f"{where}: {what} must be a list of at least 4 [x, y] points (a closed polygon repeats its first "
            f"point at the end), got {type(raw).__name__} "
            f"of length {len(raw) if isinstance(raw, list) else '-'}"
        )
    pts = []
    for i, p in enumerate(raw):
        if (
            not isinstance(p, list | tuple)
            or len(p) != 2
            or not all(isinstance(c, int | float) and not isinstance(c, bool) for c in p)
        ):
            raise ArenaError(f"{where}: {what} point {i} must be [x, y] with two numbers, got {p!r}")
        if not all(math.isfinite(c) for c in p):
            raise ArenaError(f"{where}: {what} point {i} is not finite: {p!r}")
        pts.append((float(p[0]) * scale, float(p[1]) * scale))
    points = np.asarray(pts, dtype=np.float64)
    if np.linalg.norm(points[0] - points[-1]) > CLOSE_TOL:
        raise ArenaError(
            f"{where}: {what} is not closed: its last point {raw[-1]} must equal its first point {raw[0]}"
        )
    points[-1] = points[0]
    crossing = first_self_intersection(points)
    if crossing is not None:
        i, j = crossing
        raise ArenaError(
            f"{where}: {what} is self-intersecting: edge {i} ({raw[i]} -> {raw[i + 1]}) crosses edge {j} "
            f"({raw[j]} -> {raw[j + 1]})"
        )
    if abs(polygon_area(points)) < 1e-9:
        raise ArenaError(f"{where}: {what} has zero area")
    if polygon_area(points) < 0:  # store counter-clockwise
        points = points[::-1].copy()
    return points


def _obstacle(k: int, ob: object, walls: np.ndarray, scale: float, where: str) -> Obstacle:
    label = f"obstacle {k}"
    if not isinstance(ob, dict):
        raise ArenaError(f"{where}: {label} must be an object with a 'polygon', got {type(ob).__name__}")
    bad = sorted(set(ob) - OBSTACLE_KEYS)
    if bad:
        raise ArenaError(f"{where}: {label}: unknown keys {bad}; allowed keys are {sorted(OBSTACLE_KEYS)}")
    if "polygon" not in ob:
        raise ArenaError(f"{where}: {label}: missing key 'polygon'")
    name = ob.get("name", label)
    kind = ob.get("kind", "obstacle")
    if not isinstance(name, str) or not isinstance(kind, str):
        raise ArenaError(f"{where}: {label}: 'name' and 'kind' must be strings")
    poly = _polygon(ob["polygon"], scale, f"{label} ({name}) polygon", where)
    wall_segs = polygon_segments(walls)
    inside = points_in_polygon(poly[:-1, 0], poly[:-1, 1], walls)
    for (x, y), ok in zip(poly[:-1], inside, strict=True):
        if not ok and nearest_distance(float(x), float(y), wall_segs) > 1e-9:
            raise ArenaError(f"{where}: {label} ({name}) has a corner ({x:g}, {y:g}) [m] outside the walls")
    return Obstacle(name=name, kind=kind, polygon=poly)


def parse_arena(data: object, where: str, robot_radius: float = 0.25, clearance: float = 0.6) -> Arena:
    """Validate a decoded arena file and build the Arena.

    :param data: the decoded JSON
    :param where: the file's name, for the error messages
    :param robot_radius: the body's radius [m]: obstacles closer than this to each other leave no room
    :param clearance: some free point must be at least this far from every wall and obstacle [m]
        (the environment asks for room to start inside its lane)
    """
    if not isinstance(data, dict):
        raise ArenaError(f"{where}: an arena file must hold one JSON object, got {type(data).__name__}")
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ArenaError(f"{where}: unknown keys {unknown}; allowed keys are {sorted(TOP_KEYS)}")
    if "walls" not in data:
        raise ArenaError(f"{where}: missing key 'walls' (the outer wall polygon)")
    units = data.get("units", "m")
    if not isinstance(units, str):
        raise ArenaError(
            f"{where}: 'units' must be a string, one of {sorted(UNIT_SCALE)}, "
            f"got {type(units).__name__} {units!r}"
        )
    if units not in UNIT_SCALE:
        raise ArenaError(f"{where}: unknown units {units!r}; use one of {sorted(UNIT_SCALE)}")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ArenaError(f"{where}: {key!r} must be a string, got {type(data[key]).__name__}")
    scale = UNIT_SCALE[units]
    walls = _polygon(data["walls"], scale, "'walls'", where)
    raw_obstacles = data.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        raise ArenaError(f"{where}: 'obstacles' must be a list, got {type(raw_obstacles).__name__}")
    obstacles = [_obstacle(k, ob, walls, scale, where) for k, ob in enumerate(raw_obstacles)]
    arena = Arena(
        name=str(data.get("name", Path(where).stem)),
        walls=walls,
        obstacles=tuple(obstacles),
        source=where,
        description=str(data.get("description", "")),
    )
    best = max_clearance(arena)
    need = max(robot_radius, clearance)
    if best < need:
        raise ArenaError(
            f"{where}: no room for the robot: the freest point is {best:.3f} m "
            "from the nearest wall or obstacle, "
            f"but at least {need:.3f} m is needed (robot radius {robot_radius} m, clearance {clearance} m)"
        )
    return arena


def max_clearance(arena: Arena, step: float = 0.05) -> float:
    """The largest distance from any free point (on a ``step`` lattice [m]) to the nearest edge [m]."""
    x0, y0, x1, y1 = arena.bounds
    xs, ys = np.meshgrid(np.arange(x0 + step / 2, x1, step), np.arange(y0 + step / 2, y1, step))
    xs = xs.ravel()
    ys = ys.ravel()
    free = arena.is_free(xs, ys)
    best = 0.0
    for x, y in zip(xs[free], ys[free], strict=True):
        d = nearest_distance(float(x), float(y), arena.segments)
        best = max(best, d)
    return best


def load_arena(arena: str | Path, robot_radius: float = 0.25, clearance: float = 0.6) -> Arena:
    """Load and validate an arena: a shipped name (``"room"``, ``"furnished"``) or a path to a JSON file.

    :param arena: shipped name or path
    :param robot_radius: the body's radius [m]
    :param clearance: some free point must be at least this far from every edge [m]
    :raises ArenaError: (a ValueError) naming the file and the problem
    """
    path = resolve_arena_path(arena)
    where = str(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ArenaError(f"{where}: not valid JSON: {exc}") from exc
    except UnicodeDecodeError as exc:
        raise ArenaError(f"{where}: not a UTF-8 text file: {exc}") from exc
    return parse_arena(data, where, robot_radius=robot_radius, clearance=clearance)
