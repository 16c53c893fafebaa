"""Planar geometry of the simulator: segments, rays, discs, wedges.

All lengths in metres, angles in radians, counter-clockwise from the world x axis. Walls and obstacles
are stored as one ``(n, 4)`` float64 array of segments ``[ax, ay, bx, by]``. The kernels are compiled
with numba (``cache=True``) because the environment calls them tens of thousands of times a second.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numba import njit

EPS = 1e-12


@njit(cache=True)
def ray_cast(ox: float, oy: float, dx: float, dy: float, segs: np.ndarray, max_range: float):
    """Distance along the unit ray (ox, oy) + t (dx, dy) to the first segment hit, capped at max_range [m].

    Returns ``(t, cos_incidence)``: the cosine of the angle between the ray and the hit segment's normal
    (1 = head-on, 0 = grazing); ``(max_range, 1.0)`` when nothing is hit.
    """
    best = max_range
    best_cos = 1.0
    for k in range(segs.shape[0]):
        ax = segs[k, 0]
        ay = segs[k, 1]
        ex = segs[k, 2] - ax
        ey = segs[k, 3] - ay
        den = dx * ey - dy * ex  # cross(d, e)
        if abs(den) < EPS:
            continue
        wx = ax - ox
        wy = ay - oy
        t = (wx * ey - wy * ex) / den  # along the ray
        u = (wx * dy - wy * dx) / den  # along the segment, 0..1
        if t >= 0.0 and u >= 0.0 and u <= 1.0 and t < best:
            best = t
            best_cos = abs(den) / math.sqrt(ex * ex + ey * ey)
    return best, best_cos


@njit(cache=True)
def point_segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Euclidean distance from point p to segment ab [m]."""
    ex = bx - ax
    ey = by - ay
    ll = ex * ex + ey * ey
    u = 0.0
    if ll > EPS:
        u = ((px - ax) * ex + (py - ay) * ey) / ll
        u = min(1.0, max(0.0, u))
    qx = ax + u * ex - px
    qy = ay + u * ey - py
    return math.sqrt(qx * qx + qy * qy)


@njit(cache=True)
def nearest_distance(px: float, py: float, segs: np.ndarray) -> float:
    """Distance from point p to the nearest segment [m] (the true, geometric clearance of a centre)."""
    best = np.inf
    for k in range(segs.shape[0]):
        d = point_segment_distance(px, py, segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3])
        if d < best:
            best = d
    return best


@njit(cache=True)
def nearest_distances(px: np.ndarray, py: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """``nearest_distance`` for every point of two flat arrays [m]."""
    out = np.empty(px.shape[0])
    for i in range(px.shape[0]):
        out[i] = nearest_distance(px[i], py[i], segs)
    return out


@njit(cache=True)
def nearest_point(px: float, py: float, segs: np.ndarray):
    """The point of the segments nearest to p, as (x, y, distance)."""
    best = np.inf
    bx_ = px
    by_ = py
    for k in range(segs.shape[0]):
        ax = segs[k, 0]
        ay = segs[k, 1]
        ex = segs[k, 2] - ax
        ey = segs[k, 3] - ay
        ll = ex * ex + ey * ey
        u = 0.0
        if ll > EPS:
            u = min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / ll))
        qx = ax + u * ex
        qy = ay + u * ey
        d = math.sqrt((qx - px) ** 2 + (qy - py) ** 2)
        if d < best:
            best = d
            bx_ = qx
            by_ = qy
    return bx_, by_, best


@njit(cache=True)
def _circle_point_toi(px: float, py: float, vx: float, vy: float, r: float, qx: float, qy: float) -> float:
    """First t in [0, 1] at which the disc (p + t v, r) touches point q; 2.0 if never."""
    wx = px - qx
    wy = py - qy
    a = vx * vx + vy * vy
    b = wx * vx + wy * vy
    c = wx * wx + wy * wy - r * r
    if c <= 0.0:  # already touching: blocked only when moving closer
        return 0.0 if b < 0.0 else 2.0
    if a < EPS or b >= 0.0:
        return 2.0
    disc = b * b - a * c
    if disc < 0.0:
        return 2.0
    t = (-b - math.sqrt(disc)) / a
    return t if t <= 1.0 else 2.0


@njit(cache=True)
def sweep_disc(px: float, py: float, vx: float, vy: float, r: float, segs: np.ndarray) -> float:
    """Time of first contact t in [0, 1] of a disc of radius r moving from p by v against the segments.

    Returns 1.0 when the whole move is free. Exact (line parts and end points of every segment), so a
    disc cannot tunnel through a thin wall or graze a corner unseen.
    """
    best = 1.0
    for k in range(segs.shape[0]):
        ax = segs[k, 0]
        ay = segs[k, 1]
        bx = segs[k, 2]
        by = segs[k, 3]
        ex = bx - ax
        ey = by - ay
        ll = math.sqrt(ex * ex + ey * ey)
        if ll < EPS:
            continue
        nx = -ey / ll
        ny = ex / ll
        s0 = (px - ax) * nx + (py - ay) * ny  # signed distance of the centre to the line
        sv = vx * nx + vy * ny
        t = 2.0
        if s0 >= r and sv < 0.0:
            t = (s0 - r) / (-sv)
        elif s0 <= -r and sv > 0.0:
            t = (-r - s0) / sv
        elif abs(s0) < r and s0 * sv < 0.0:
            t = 0.0  # already within reach of the line, moving towards it
        if t <= best:
            cx = px + t * vx - ax
            cy = py + t * vy - ay
            u = (cx * ex + cy * ey) / (ll * ll)
            if u >= 0.0 and u <= 1.0:
                best = t
        ta = _circle_point_toi(px, py, vx, vy, r, ax, ay)
        if ta < best:
            best = ta
        tb = _circle_point_toi(px, py, vx, vy, r, bx, by)
        if tb < best:
            best = tb
    return best


@njit(cache=True)
def wedge_distance(
    px: float, py: float, cx: float, cy: float, half_angle: float, segs: np.ndarray, max_range: float
) -> float:
    """Exact distance from p to the nearest segment point inside the wedge around unit direction c.

    The wedge spans ``half_angle`` [rad] either side of c (half_angle < pi/2). The part of a segment
    inside a convex wedge is a sub-segment; the nearest point of it is its foot of perpendicular or one
    of its ends, which are original end points or crossings of the wedge's two edge rays.
    """
    cos_h = math.cos(half_angle)
    sin_h = math.sin(half_angle)
    # the two edge rays of the wedge
    lx = cx * cos_h - cy * sin_h
    ly = cx * sin_h + cy * cos_h
    rx = cx * cos_h + cy * sin_h
    ry = -cx * sin_h + cy * cos_h
    best = max_range
    for k in range(segs.shape[0]):
        ax = segs[k, 0]
        ay = segs[k, 1]
        bx = segs[k, 2]
        by = segs[k, 3]
        # candidate points: ends, foot of the perpendicular
        for m in range(3):
            if m == 0:
                qx, qy = ax, ay
            elif m == 1:
                qx, qy = bx, by
            else:
                ex = bx - ax
                ey = by - ay
                ll = ex * ex + ey * ey
                if ll < EPS:
                    continue
                u = ((px - ax) * ex + (py - ay) * ey) / ll
                if u <= 0.0 or u >= 1.0:
                    continue
                qx = ax + u * ex
                qy = ay + u * ey
            wx = qx - px
            wy = qy - py
            d = math.sqrt(wx * wx + wy * wy)
            if d < best and wx * cx + wy * cy >= d * cos_h - 1e-12:
                best = d
    # crossings of the wedge edges
    tl, _ = ray_cast(px, py, lx, ly, segs, best)
    if tl < best:
        best = tl
    tr, _ = ray_cast(px, py, rx, ry, segs, best)
    if tr < best:
        best = tr
    return best


# ---------------------------------------------------------------------------------------------------------
# Plain-Python helpers for validating polygons (run once when an arena is loaded).


def polygon_segments(points: np.ndarray) -> np.ndarray:
    """Segments ``(n, 4)`` of a closed polygon given as ``(n + 1, 2)`` points, the last equal to the first."""
    return np.concatenate([points[:-1], points[1:]], axis=1).astype(np.float64)


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy) -> float:
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def _on_segment(px, py, qx, qy, rx, ry, o, tol) -> bool:
    # r lies on segment pq (collinear within tol and inside its bounding box)
    return (
        abs(o) <= tol
        and min(px, qx) - tol <= rx <= max(px, qx) + tol
        and (min(py, qy) - tol <= ry <= max(py, qy) + tol)
    )


@njit(cache=True)
def _segments_cross_kernel(s: np.ndarray, t: np.ndarray, tol: float) -> bool:
    ax, ay, bx, by = s[0], s[1], s[2], s[3]
    cx, cy, dx, dy = t[0], t[1], t[2], t[3]
    o1 = _orient(ax, ay, bx, by, cx, cy)
    o2 = _orient(ax, ay, bx, by, dx, dy)
    o3 = _orient(cx, cy, dx, dy, ax, ay)
    o4 = _orient(cx, cy, dx, dy, bx, by)
    if ((o1 > tol and o2 < -tol) or (o1 < -tol and o2 > tol)) and (
        (o3 > tol and o4 < -tol) or (o3 < -tol and o4 > tol)
    ):
        return True
    return (
        _on_segment(ax, ay, bx, by, cx, cy, o1, tol)
        or _on_segment(ax, ay, bx, by, dx, dy, o2, tol)
        or _on_segment(cx, cy, dx, dy, ax, ay, o3, tol)
        or _on_segment(cx, cy, dx, dy, bx, by, o4, tol)
    )


def _segments_cross(s: np.ndarray, t: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether two segments intersect (touching included)."""
    return bool(_segments_cross_kernel(np.asarray(s, np.float64), np.asarray(t, np.float64), tol))


@njit(cache=True)
def _first_self_intersection_kernel(segs: np.ndarray) -> tuple[int, int]:
    # every pair of edges, in order (i, then j > i), compiled: O(n²) but ~10 ns a pair
    n = segs.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                # adjacent edges share a vertex; they intersect elsewhere only if they fold back
                eix = segs[i, 2] - segs[i, 0]
                eiy = segs[i, 3] - segs[i, 1]
                ejx = segs[j, 2] - segs[j, 0]
                ejy = segs[j, 3] - segs[j, 1]
                cross = eix * ejy - eiy * ejx
                if abs(cross) < 1e-12 and eix * ejx + eiy * ejy < 0.0:
                    return i, j
                continue
            if _segments_cross_kernel(segs[i], segs[j], 1e-9):
                return i, j
    return -1, -1


def first_self_intersection(points: np.ndarray) -> tuple[int, int] | None:
    """Indices (i, j) of two non-adjacent edges of a closed polygon that intersect, or None if simple.

    Every pair of edges is checked (compiled): callers bound the number of vertices
    (``wallfollow.world.arena.MAX_VERTICES``).
    """
    i, j = _first_self_intersection_kernel(np.ascontiguousarray(polygon_segments(points)))
    return None if i < 0 else (int(i), int(j))


@njit(cache=True)
def max_free_clearance(
    xs: np.ndarray, ys: np.ndarray, segs: np.ndarray, starts: np.ndarray, cap: float, budget: float
) -> tuple[float, bool]:
    """The largest distance to the nearest segment over the free points of the lattice xs × ys [m].

    A point is free when it lies inside polygon 0 (the walls) and outside every other polygon, by the
    even-odd rule exactly as ``points_in_polygon`` computes it; polygon k is
    ``segs[starts[k]:starts[k + 1]]``. The search stops as soon as the largest distance reaches ``cap`` (and
    returns it); otherwise the value is exactly the maximum of ``nearest_distance`` over the free points.
    Each point costs one visit of every segment (two when it is free): past ``budget`` visits the search
    gives up.

    :return: (the distance, whether the search completed within the budget)
    """
    best = 0.0
    n_polygons = starts.shape[0] - 1
    n_segs = segs.shape[0]
    work = 0.0
    for iy in range(ys.shape[0]):
        py = ys[iy]
        for ix in range(xs.shape[0]):
            work += n_segs
            if work > budget:
                return best, False
            px = xs[ix]
            free = True
            for k in range(n_polygons):
                inside = False
                for m in range(starts[k], starts[k + 1]):
                    ay = segs[m, 1]
                    by = segs[m, 3]
                    if (ay > py) != (by > py):
                        ax = segs[m, 0]
                        xcross = ax + (py - ay) * (segs[m, 2] - ax) / (by - ay)
                        if px < xcross:
                            inside = not inside
                if inside != (k == 0):
                    free = False
                    break
            if not free:
                continue
            work += n_segs
            d = nearest_distance(px, py, segs)
            if d > best:
                best = d
                if best >= cap:
                    return best, True
    return best, True


def polygon_area(points: np.ndarray) -> float:
    """Signed area of a closed polygon [m²] (positive when counter-clockwise)."""
    x = points[:, 0]
    y = points[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def points_in_polygon(px: np.ndarray, py: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Even-odd rule: which of the points (px, py) lie inside the closed polygon (vectorised)."""
    inside = np.zeros(np.shape(px), dtype=bool)
    for (ax, ay), (bx, by) in itertools.pairwise(points):
        cond = (ay > py) != (by > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xcross = ax + (py - ay) * (bx - ax) / (by - ay)
        inside ^= cond & (px < xcross)
    return inside
