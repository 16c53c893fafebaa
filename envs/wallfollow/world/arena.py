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

Anything else is refused, with an error naming the problem and the file. Loading is bounded in time and
memory by stated limits: a regular file of at most ``MAX_FILE_BYTES`` (1 MiB), at most ``MAX_VERTICES``
(2,000) points over all polygons, coordinates within ``MAX_COORDINATE`` (1,000 m) of the origin, walls
whose bounding box is at most ``MAX_EXTENT`` (100 m) on each side, and a clearance check (a 5 cm lattice
over the walls' bounding box, against every edge, stopping at the first point with room) of at most
``MAX_CLEARANCE_WORK`` point-edge checks.
"""

from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import NamedTuple

import numpy as np

from wallfollow.world.geometry import (
    first_self_intersection,
    max_free_clearance,
    nearest_distance,
    points_in_polygon,
    polygon_area,
    polygon_segments,
)

UNIT_SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001}  # [m per unit]
TOP_KEYS = frozenset({"name", "description", "units", "walls", "obstacles"})
OBSTACLE_KEYS = frozenset({"name", "kind", "polygon"})
CLOSE_TOL = 1e-9  # [m] first and last point of a polygon must coincide within this
MAX_FILE_BYTES = 2**20  # an arena file is read with a bounded read of at most this many bytes
MAX_VERTICES = 2000  # points over all polygons (the shipped arenas have 11 and 36)
MAX_COORDINATE = 1000.0  # [m] |x| and |y| of every point
MAX_EXTENT = 100.0  # [m] the walls' bounding box, each side
MAX_CLEARANCE_WORK = 2 * 10**8  # point-edge checks of the clearance search (max_clearance): ~1 s
CLEARANCE_STEP = 0.05  # [m] the clearance check's lattice


class ArenaError(ValueError):
    """A malformed arena file; the message names the file and the problem."""


class Bounds(NamedTuple):
    """An axis-aligned bounding box [m] (a tuple: it unpacks and compares as one)."""

    x_min: float
    y_min: float
    x_max: float
    y_max: float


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
    def bounds(self) -> Bounds:
        """(x_min, y_min, x_max, y_max) of the walls [m]."""
        return Bounds(
            float(self.walls[:, 0].min()),
            float(self.walls[:, 1].min()),
            float(self.walls[:, 0].max()),
            float(self.walls[:, 1].max()),
        )

    def is_free(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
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
    try:
        info = os.stat(path)  # no open: a FIFO would block
    except FileNotFoundError:
        raise ArenaError(f"arena file {str(path)!r} does not exist") from None
    except OSError as exc:
        raise ArenaError(f"arena file {str(path)!r} cannot be read: {exc}") from exc
    if not stat.S_ISREG(info.st_mode):
        raise ArenaError(
            f"arena file {str(path)!r} is not a regular file (a directory, a FIFO or a device):"
            " expected a JSON file"
        )
    return path


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _polygon(raw, scale: float, what: str, where: str) -> np.ndarray:
    if not isinstance(raw, list) or len(raw) < 4:
        raise ArenaError(
            f"{where}: {what} must be a list of at least 4 [x, y] points (a closed polygon repeats its first "
            f"point at the end), got {type(raw).__name__} "
            f"of length {len(raw) if isinstance(raw, list) else '-'}"
        )
    if len(raw) > MAX_VERTICES:
        raise ArenaError(
            f"{where}: {what} has {len(raw)} points, more than wallfollow.world.arena.MAX_VERTICES ="
            f" {MAX_VERTICES}"
        )
    pts = []
    for i, p in enumerate(raw):
        if (
            not isinstance(p, list | tuple)
            or len(p) != 2
            or not all(isinstance(c, int | float) and not isinstance(c, bool) for c in p)
        ):
            raise ArenaError(f"{where}: {what} point {i} must be [x, y] with two numbers, got {_short(p)}")
        if not all(isinstance(c, float) or abs(c) <= 10**30 for c in p) or not all(
            math.isfinite(c) for c in p
        ):
            raise ArenaError(f"{where}: {what} point {i} is not finite: {_short(p)}")
        x, y = float(p[0]) * scale, float(p[1]) * scale
        if not (abs(x) <= MAX_COORDINATE and abs(y) <= MAX_COORDINATE):
            raise ArenaError(
                f"{where}: {what} point {i} ({x:g}, {y:g}) [m] is more than"
                f" wallfollow.world.arena.MAX_COORDINATE = {MAX_COORDINATE:g} m from the origin"
            )
        pts.append((x, y))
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


def _check_keys(
    data: object, allowed: frozenset[str] | set[str], required: str, head: str, not_object: str, missing: str
) -> dict[str, object]:
    """Refuse what is not a JSON object, holds keys outside ``allowed`` or lacks ``required``; return it."""
    if not isinstance(data, dict):
        raise ArenaError(f"{not_object}, got {type(data).__name__}")
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise ArenaError(f"{head}: unknown keys {unknown}; allowed keys are {sorted(allowed)}")
    if required not in data:
        raise ArenaError(f"{head}: {missing}")
    return data


def _obstacle(k: int, ob: object, walls: np.ndarray, scale: float, where: str) -> Obstacle:
    label = f"obstacle {k}"
    ob = _check_keys(
        ob,
        OBSTACLE_KEYS,
        "polygon",
        f"{where}: {label}",
        not_object=f"{where}: {label} must be an object with a 'polygon'",
        missing="missing key 'polygon'",
    )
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
    data = _check_keys(
        data,
        TOP_KEYS,
        "walls",
        where,
        not_object=f"{where}: an arena file must hold one JSON object",
        missing="missing key 'walls' (the outer wall polygon)",
    )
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
    raw_obstacles = data.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        raise ArenaError(f"{where}: 'obstacles' must be a list, got {type(raw_obstacles).__name__}")
    total = sum(
        len(p)
        for p in [data["walls"], *(o.get("polygon") for o in raw_obstacles if isinstance(o, dict))]
        if isinstance(p, list)
    )
    if total > MAX_VERTICES:
        raise ArenaError(
            f"{where}: the arena has {total} points over all polygons, more than"
            f" wallfollow.world.arena.MAX_VERTICES = {MAX_VERTICES}"
        )
    walls = _polygon(data["walls"], scale, "'walls'", where)
    width, height = np.ptp(walls[:, 0]), np.ptp(walls[:, 1])
    if max(width, height) > MAX_EXTENT:
        raise ArenaError(
            f"{where}: the walls span {width:g} x {height:g} m, more than wallfollow.world.arena.MAX_EXTENT ="
            f" {MAX_EXTENT:g} m on a side"
        )
    obstacles = [_obstacle(k, ob, walls, scale, where) for k, ob in enumerate(raw_obstacles)]
    arena = Arena(
        name=str(data.get("name", Path(where).stem)),
        walls=walls,
        obstacles=tuple(obstacles),
        source=where,
        description=str(data.get("description", "")),
    )
    need = max(robot_radius, clearance)
    best = max_clearance(arena, cap=need, where=where)
    if best < need:
        raise ArenaError(
            f"{where}: no room for the robot: the freest point is {best:.3f} m "
            "from the nearest wall or obstacle, "
            f"but at least {need:.3f} m is needed (robot radius {robot_radius} m, clearance {clearance} m)"
        )
    return arena


def max_clearance(
    arena: Arena, step: float = CLEARANCE_STEP, cap: float = math.inf, where: str | None = None
) -> float:
    """The largest distance from any free point (on a ``step`` lattice [m]) to the nearest edge [m].

    :param cap: stop as soon as a free point this far from every edge is found (the result is then at
        least ``cap``; below it, the exact maximum)
    :param where: the file, for the error message
    :raises ArenaError: when the search needs more than ``MAX_CLEARANCE_WORK`` point-edge checks
    """
    x0, y0, x1, y1 = arena.bounds
    xs = np.arange(x0 + step / 2, x1, step)
    ys = np.arange(y0 + step / 2, y1, step)
    starts = np.cumsum([0] + [len(p) - 1 for p in arena.polygons]).astype(np.int64)
    best, complete = max_free_clearance(xs, ys, arena.segments, starts, float(cap), float(MAX_CLEARANCE_WORK))
    if not complete:
        raise ArenaError(
            f"{where or arena.source}: checking the room for the robot ({len(xs) * len(ys):,} lattice"
            f" points of {step} m against {len(arena.segments)} edges) found no point far enough from the"
            f" walls within wallfollow.world.arena.MAX_CLEARANCE_WORK = {MAX_CLEARANCE_WORK:,} point-edge"
            " checks: use fewer vertices or a smaller arena"
        )
    return float(best)


def _parse_int(text: str) -> int | float:
    # JSON integers: a huge one (thousands of digits) becomes a float (inf past 1e308) instead of costing
    # a quadratic conversion or raising Python's int-digits limit; any sane coordinate stays exact
    return int(text) if len(text) <= 30 else float(text)


def _read_bounded(path: Path, where: str) -> bytes:
    """The file's bytes, at most MAX_FILE_BYTES, opened without blocking and checked to be a regular file."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise ArenaError(f"{where}: cannot be read: {exc}") from exc
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ArenaError(
                f"{where}: not a regular file (a directory, a FIFO or a device): expected a JSON file"
            )
        with os.fdopen(fd, "rb", closefd=False) as file:
            blob = file.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ArenaError(f"{where}: cannot be read: {exc}") from exc
    finally:
        os.close(fd)
    if len(blob) > MAX_FILE_BYTES:
        raise ArenaError(
            f"{where}: larger than wallfollow.world.arena.MAX_FILE_BYTES = {MAX_FILE_BYTES:,} bytes"
            " (an arena file is a few KB)"
        )
    return blob


def load_arena(arena: str | Path, robot_radius: float = 0.25, clearance: float = 0.6) -> Arena:
    """Load and validate an arena: a shipped name (``"room"``, ``"furnished"``) or a path to a JSON file.

    :param arena: shipped name or path
    :param robot_radius: the body's radius [m]
    :param clearance: some free point must be at least this far from every edge [m]
    :raises ArenaError: (a ValueError) naming the file and the problem
    """
    path = resolve_arena_path(arena)
    where = str(path)
    blob = _read_bounded(path, where)
    try:
        data = json.loads(blob.decode("utf-8"), parse_int=_parse_int, parse_constant=float)
    except json.JSONDecodeError as exc:
        raise ArenaError(f"{where}: not valid JSON: {exc}") from exc
    except UnicodeDecodeError as exc:
        raise ArenaError(f"{where}: not a UTF-8 text file: {exc}") from exc
    except RecursionError as exc:
        raise ArenaError(f"{where}: not valid JSON: nested too deeply ({exc})") from exc
    return parse_arena(data, where, robot_radius=robot_radius, clearance=clearance)
