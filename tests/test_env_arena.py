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
