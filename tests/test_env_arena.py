"""Arena files: the shipped rooms, a user's own file, and clear errors for malformed files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from env_helpers import box, write_arena
from wallfollow import ArenaError, WallFollowingEnv, load_arena, shipped_arenas
from wallfollow.world.arena import max_clearance


def test_shipped_arenas():
    assert {"room", "furnished"} <= set(shipped_arenas())
    room = load_arena("room")
    furnished = load_arena("furnished")
    x0, y0, x1, y1 = room.bounds
    assert (x1 - x0, y1 - y0) == (8.0, 6.0)  # about 8 × 6 m (environment.md, note 14)
    # the furnished room is the room plus furniture
    assert np.array_equal(room.walls, furnished.walls)
    assert {o.kind for o in furnished.obstacles} == {"shelf", "table"}
    assert not room.obstacles


def corner_kinds(polygon: np.ndarray) -> set[str]:
    """'convex' / 'concave' corners of a counter-clockwise wall polygon, seen from inside the room."""
    kinds = set()
    pts = polygon[:-1]
    for i in range(len(pts)):
        a, b, c = pts[i - 1], pts[i], pts[(i + 1) % len(pts)]
        cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        kinds.add("concave" if cross > 0 else "convex")
    return kinds


def test_the_room_has_concave_and_convex_corners():
    assert corner_kinds(load_arena("room").walls) == {"concave", "convex"}


def test_a_users_file_by_path_in_centimetres(tmp_path):
    path = write_arena(tmp_path, [[0, 0], [500, 0], [500, 400], [0, 400], [0, 0]], name="mine")
    data = json.loads(path.read_text())
    data["units"] = "cm"
    path.write_text(json.dumps(data))
    arena = load_arena(str(path))
    assert arena.bounds == (0.0, 0.0, 5.0, 4.0)
    env = WallFollowingEnv(arena=path)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert env.arena.source == str(path)


def test_to_dict_round_trips(tmp_path):
    arena = load_arena("furnished")
    path = tmp_path / "copy.json"
    path.write_text(json.dumps(arena.to_dict()))
    again = load_arena(path)
    assert np.array_equal(again.segments, arena.segments)


ROOM = box(0, 0, 6, 5)
MALFORMED = [
    ({"walls": [[0, 0], [6, 0], [6, 5], [0, 5]]}, "not closed"),
    ({"walls": [[0, 0], [6, 0], [0, 5], [6, 5], [0, 0]]}, "self-intersecting"),
    ({"walls": box(0, 0, 0.9, 0.9)}, "no room for the robot"),
    ({"walls": ROOM, "doors": []}, "unknown keys \\['doors'\\]"),
    ({"walls": ROOM, "units": 1}, "'units' must be a string"),
    ({"walls": ROOM, "units": "ft"}, "unknown units 'ft'"),
    ({"walls": [[0, 0], [6, 0], ["6", 5], [0, 5], [0, 0]]}, "two numbers"),
    ({"walls": [[0, 0], [6, 0], [0, 0]]}, "at least 4"),
    ({"units": "m"}, "missing key 'walls'"),
    ({"walls": ROOM, "obstacles": [{"polygon": box(5, 4, 7, 6)}]}, "outside the walls"),
    (
        {"walls": ROOM, "obstacles": [{"polygon": box(1, 1, 2, 2), "height": 1}]},
        "unknown keys \\['height'\\]",
    ),
    ({"walls": ROOM, "obstacles": [{"polygon": [[1, 1], [2, 1], [2, 2], [1, 2]]}]}, "not closed"),
    ({"walls": ROOM, "obstacles": {"polygon": box(1, 1, 2, 2)}}, "'obstacles' must be a list"),
    ({"walls": [[0, 0], [6, 0], [6, float("nan")], [0, 5], [0, 0]]}, "not finite"),
    ([1, 2, 3], "one JSON object"),
]


@pytest.mark.parametrize("data,message", MALFORMED)
def test_malformed_arena_files_name_the_problem_and_the_file(tmp_path, data, message):
    path = tmp_path / "bad_arena.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ArenaError, match=message) as err:
        load_arena(path)
    assert str(path) in str(err.value)
    # the environment raises the same error (a ValueError)
    with pytest.raises(ValueError, match=message):
        WallFollowingEnv(arena=path)


def test_invalid_json_and_missing_files(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text("{ walls: ")
    with pytest.raises(ArenaError, match="not valid JSON") as err:
        load_arena(path)
    assert str(path) in str(err.value)
    with pytest.raises(ArenaError, match="does not exist"):
        load_arena(tmp_path / "nope.json")
    with pytest.raises(ArenaError, match="unknown arena 'attic'"):
        load_arena("attic")


def test_no_room_to_start_inside_the_lane(tmp_path):
    # a corridor 1.1 m wide: the freest point is 0.55 m from the walls, the lane needs 0.65 m to start
    path = write_arena(tmp_path, box(0, 0, 10, 1.1), name="narrow")
    with pytest.raises(ArenaError, match="no room for the robot"):
        WallFollowingEnv(arena=path)
    assert max_clearance(load_arena(path, clearance=0.3)) == pytest.approx(0.55, abs=0.03)


# ---------------------------------------------------------------------------------- hostile files (issue 9)
def _circle(n: int, radius: float, centre: float = 0.0) -> list[list[float]]:
    angles = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    points = (np.c_[np.cos(angles), np.sin(angles)] * radius + centre).tolist()
    return points + points[:1]


def _refused(path, message):
    with pytest.raises(ArenaError, match=message) as err:
        load_arena(path)
    assert str(path) in str(err.value)


def test_too_many_vertices_are_refused_by_the_stated_limit(tmp_path):
    path = write_arena(tmp_path, _circle(20_000, 10.0), name="many")
    _refused(path, r"20001 points over all polygons, more than wallfollow.world.arena.MAX_VERTICES = 2000")
    obstacles = [box(x, 1, x + 0.03, 1.03) for x in 0.5 + 0.038 * np.arange(500)]  # 500 obstacles x 5 points
    path = write_arena(tmp_path, box(0, 0, 20, 20), obstacles=obstacles, name="crowded")
    _refused(path, r"2505 points over all polygons, more than wallfollow.world.arena.MAX_VERTICES = 2000")


def test_the_most_vertices_allowed_load(tmp_path):
    walls = _circle(1_999, 5.0)
    arena = load_arena(write_arena(tmp_path, walls, name="round"))
    assert len(arena.segments) == 1_999
    assert max_clearance(arena) == pytest.approx(5.0, abs=0.05)


@pytest.mark.parametrize(
    ("side", "message"),
    [
        (1_000.0, r"walls span 1000 x 1000 m, more than wallfollow.world.arena.MAX_EXTENT = 100 m"),
        (1e6, r"more than wallfollow.world.arena.MAX_COORDINATE = 1000 m from the origin"),
        (1e300, r"MAX_COORDINATE"),
    ],
)
def test_huge_arenas_are_refused_by_the_stated_limits(tmp_path, side, message):
    _refused(write_arena(tmp_path, box(0, 0, side, side), name="huge"), message)


def test_the_largest_extent_allowed_loads(tmp_path):
    arena = load_arena(write_arena(tmp_path, box(0, 0, 100, 100), name="hall"))
    assert arena.bounds == (0.0, 0.0, 100.0, 100.0)


def test_a_clearance_search_past_its_work_limit_is_refused(tmp_path, monkeypatch):
    from wallfollow.world import arena as arena_module

    monkeypatch.setattr(arena_module, "MAX_CLEARANCE_WORK", 1_000)
    _refused(
        write_arena(tmp_path, box(0, 0, 6, 5), name="room"),
        "within wallfollow.world.arena.MAX_CLEARANCE_WORK",
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"walls": ' + "[" * 100_000 + "]" * 100_000 + "}", "nested too deeply"),
        ('{"walls": [[0, 0], [' + "9" * 4000 + ", 0], [6, 5], [0, 5], [0, 0]]}", "point 1 is not finite"),
        ('{"walls": [[0, 0], [' + "9" * 40 + ", 0], [6, 5], [0, 5], [0, 0]]}", "MAX_COORDINATE"),
        ('{"walls": [[0, 0], [1e300, 0], [6, 5], [0, 5], [0, 0]]}', "MAX_COORDINATE"),
        ('{"walls": [[0, 0], [Infinity, 0], [6, 5], [0, 5], [0, 0]]}', "not finite"),
    ],
)
def test_hostile_json_gets_an_arena_error(tmp_path, text, message):
    path = tmp_path / "hostile.json"
    path.write_text(text)
    _refused(path, message)


def test_a_file_past_the_size_limit_is_refused_after_a_bounded_read(tmp_path):
    path = tmp_path / "big.json"
    path.write_text('{"walls": ' + json.dumps(ROOM) + ', "description": "' + "x" * 2**20 + '"}')
    _refused(path, r"larger than wallfollow.world.arena.MAX_FILE_BYTES = 1,048,576 bytes")


def test_directories_fifos_and_devices_are_not_regular_files(tmp_path):
    import os

    folder = tmp_path / "folder.json"
    folder.mkdir()
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)  # opening it would block until a writer came: it must never be opened
    for path in (folder, fifo, "/dev/zero"):
        with pytest.raises(ArenaError, match="is not a regular file"):
            load_arena(path)
