"""The robot-centred local occupancy grid and its 16 sectors (paper, section 4 and note 3).

The grid has 33 × 33 cells of 15 × 15 cm (paper, note 3). It is aligned with the world axes and moves
with the robot by whole cells: the robot is always inside the centre cell, and cells shifted in from
outside are unknown. Each cell holds a log-odds occupancy value l (0 = unknown, p = 0.5), updated every
step with an inverse sensor model (environment.md, note 6): along each range reading, cells closer than
the return get freer (l += log(0.3/0.7)), the cells at the return (a band of one cell) more occupied
(l += log(0.9/0.1)), nothing beyond; a max-range reading only clears. Values are clamped to
±``clamp`` so that the grid can forget. A cell is occupied when p > 0.5, i.e. l > 0.

Speed (environment.md, speed notes): every cell's offset, range and bearing from the grid centre are
constants, precomputed once (the bearing from the robot, which sits within half a cell of the centre,
follows to first order); a cell is updated only by the beam of each ring nearest its bearing.

Sectors (paper, section 4): 16 sectors of 22.5°, relative to the heading, sector 0 centred straight
ahead and numbered counter-clockwise (4 = left, 8 = behind, 12 = right) like the sensors. dist_i is the
distance from the robot's centre to the nearest occupied cell centre of sector i [m]; with none, the
distance to the grid's edge in the sector's central direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from wallfollow.world.geometry import wedge_distance
from wallfollow.world.sensors import N_RING, RING_STEP

N_SECTORS = 16
SECTOR_WIDTH = 2.0 * math.pi / N_SECTORS  # [rad] 22.5°
#: The slots of ``GridSpec.kernel_params``: cell size [m], log-odds of a free and an occupied reading,
#: the log-odds clamp, half the grid's extent [m].
GRID_CELL, GRID_L_FREE, GRID_L_OCCUPIED, GRID_CLAMP, GRID_HALF_EXTENT = range(5)
NEAR_EXACT = 0.5  # [m] cells closer than this get their bearing from the robot by atan2 (error < 2° beyond)


@dataclass(frozen=True)
class GridSpec:
    """The local occupancy grid.

    :param size: cells per side (odd: the robot sits in the centre cell); the paper's 33
    :param cell: side of a cell [m]; the paper's 0.15
    :param log_odds_free: log-odds added to cells a reading passes through; log(0.3/0.7)
    :param log_odds_occupied: log-odds added to the cells at a return; log(0.9/0.1)
    :param clamp: log-odds are kept within ±clamp so that the grid can forget
    """

    size: int = 33
    cell: float = 0.15  # [m]
    log_odds_free: float = math.log(0.3 / 0.7)
    log_odds_occupied: float = math.log(0.9 / 0.1)
    clamp: float = 3.5

    def __post_init__(self) -> None:
        if (
            not isinstance(self.size, int)
            or isinstance(self.size, bool)
            or self.size < 3
            or self.size % 2 == 0
        ):
            raise ValueError(f"GridSpec.size must be an odd int >= 3, got {self.size!r}")
        if not (math.isfinite(self.cell) and self.cell > 0):
            raise ValueError(f"GridSpec.cell must be a finite number > 0 [m], got {self.cell!r}")
        if not (self.log_odds_free < 0 < self.log_odds_occupied):
            raise ValueError("GridSpec needs log_odds_free < 0 < log_odds_occupied")
        if not (math.isfinite(self.clamp) and self.clamp > 0):
            raise ValueError(f"GridSpec.clamp must be a finite number > 0, got {self.clamp!r}")

    @property
    def half_extent(self) -> float:
        """Distance from the grid centre to its edge [m]."""
        return self.size * self.cell / 2.0

    def kernel_params(self) -> np.ndarray:
        return np.array(
            [self.cell, self.log_odds_free, self.log_odds_occupied, self.clamp, self.half_extent],
            dtype=np.float64,
        )

    def offsets(self) -> np.ndarray:
        """Per cell (i along x, j along y), from the grid centre: ``(6, n, n)`` = offset x, offset y [m],
        range ρ0 [m], bearing b0 [rad], sin(b0)/ρ0 and cos(b0)/ρ0 [1/m] (0 for the centre cell)."""
        c = self.size // 2
        idx = (np.arange(self.size) - c) * self.cell
        ox, oy = np.meshgrid(idx, idx, indexing="ij")
        rho = np.hypot(ox, oy)
        bearing = np.arctan2(oy, ox)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(rho > 0, 1.0 / rho, 0.0)
        return np.ascontiguousarray(
            np.stack([ox, oy, rho, bearing, np.sin(bearing) * inv, np.cos(bearing) * inv])
        )


def grid_cell_index(x: float, y: float, cell: float) -> tuple[int, int]:
    """Index of the world cell containing (x, y): the grid centre cell when the robot is there."""
    return math.floor(x / cell), math.floor(y / cell)


@njit(cache=True)
def grid_shift(grid: np.ndarray, di: int, dj: int, scratch: np.ndarray) -> None:
    """Move the grid's window by (di, dj) cells (the robot moved that far); cells entering are unknown (0)."""
    if di == 0 and dj == 0:
        return
    n = grid.shape[0]
    scratch[:, :] = 0.0
    for i in range(n):
        si = i + di
        if si < 0 or si >= n:
            continue
        for j in range(n):
            sj = j + dj
            if sj < 0 or sj >= n:
                continue
            scratch[i, j] = grid[si, sj]
    grid[:, :] = scratch


@njit(cache=True)
def grid_mark(grid: np.ndarray, cx: float, cy: float, px: float, py: float, params: np.ndarray) -> None:
    """Mark the cell containing the world point (px, py) as occupied for sure (a bumper contact)."""
    h = params[GRID_CELL]
    n = grid.shape[0]
    c = n // 2
    i = math.floor((px - cx) / h + 0.5) + c
    j = math.floor((py - cy) / h + 0.5) + c
    if 0 <= i < n and 0 <= j < n:
        grid[i, j] = params[GRID_CLAMP]


@njit(cache=True)
def _edge_distance(ox: float, oy: float, dx: float, dy: float, half: float) -> float:
    """Distance from (ox, oy) (relative to the grid centre) along unit (dx, dy) to the grid's edge [m]."""
    t = np.inf
    if dx > 1e-12:
        t = min(t, (half - ox) / dx)
    elif dx < -1e-12:
        t = min(t, (-half - ox) / dx)
    if dy > 1e-12:
        t = min(t, (half - oy) / dy)
    elif dy < -1e-12:
        t = min(t, (-half - oy) / dy)
    return t


@njit(cache=True)
def _inverse_model(
    lv: float, rho: float, reading: float, max_range: float, band: float, l_free: float, l_occ: float
):
    """Log-odds of a cell at range rho [m] after one reading [m] of a beam through it (environment.md, 6)."""
    if reading >= max_range:  # no echo: the beam only clears
        return lv + l_free if rho < reading else lv
    if rho < reading - band:
        return lv + l_free
    if rho <= reading + band:
        return lv + l_occ
    return lv


@njit(cache=True)
def grid_update(
    grid: np.ndarray,
    x: float,
    y: float,
    heading: float,
    cx: float,
    cy: float,
    radius: float,
    sonar: np.ndarray,
    infrared: np.ndarray,
    sonar_max: float,
    ir_max: float,
    half_cone: float,
    params: np.ndarray,
    off: np.ndarray,
    sectors: np.ndarray,
) -> None:
    """Integrate one set of range readings (centre ranges [m]) and write the 16 sector distances [m].

    (x, y, heading) is the robot's pose, (cx, cy) the world position of the grid centre cell's centre.
    """
    h = params[GRID_CELL]
    l_free = params[GRID_L_FREE]
    l_occ = params[GRID_L_OCCUPIED]
    l_max = params[GRID_CLAMP]
    half = params[GRID_HALF_EXTENT]
    band = 0.5 * h  # [m] half-width of the occupied band at a return
    ir_lateral = 0.5 * h  # [m] an infrared ray updates cells whose centre is this close to it
    ox = x - cx
    oy = y - cy
    for s in range(N_SECTORS):
        a = heading + s * SECTOR_WIDTH
        sectors[s] = _edge_distance(ox, oy, math.cos(a), math.sin(a), half)
    n = grid.shape[0]
    inv_step = 1.0 / RING_STEP
    ir_reach = ir_max + band
    for i in range(n):
        for j in range(n):
            dx = off[0, i, j] - ox
            dy = off[1, i, j] - oy
            rho = math.sqrt(dx * dx + dy * dy)  # [m] cell centre to robot centre
            if rho < radius:
                grid[i, j] = -l_max  # under the body: free for sure
                continue
            if off[2, i, j] < NEAR_EXACT:
                b = math.atan2(dy, dx)
            else:
                # the bearing from the robot, to first order in its offset from the grid centre
                b = off[3, i, j] + ox * off[4, i, j] - oy * off[5, i, j]
            kf = math.floor((b - heading) * inv_step + 0.5)
            k = int(kf) % N_RING  # the nearest beam of each ring, and the sector
            dev = b - heading - kf * RING_STEP  # [rad] off the beam's axis, |dev| <= 11.25°
            # Elfes' sonar model: an echo is most likely from the cone's axis, less so towards its edge
            q = dev / half_cone
            lv = _inverse_model(grid[i, j], rho, sonar[k], sonar_max, band, l_free, l_occ * (1.0 - q * q))
            if rho <= ir_reach:
                if rho * abs(dev) <= ir_lateral:
                    lv = _inverse_model(lv, rho, infrared[k], ir_max, band, l_free, l_occ)
            if lv > l_max:
                lv = l_max
            elif lv < -l_max:
                lv = -l_max
            grid[i, j] = lv
            if lv > 0.0 and rho < sectors[k]:
                sectors[k] = rho


@njit(cache=True)
def ideal_sectors(
    x: float, y: float, heading: float, segs: np.ndarray, max_range: float, sectors: np.ndarray
):
    """Exact sector distances [m] from the robot's centre to the nearest wall point in each sector, capped."""
    half = 0.5 * SECTOR_WIDTH
    for s in range(N_SECTORS):
        a = heading + s * SECTOR_WIDTH
        sectors[s] = wedge_distance(x, y, math.cos(a), math.sin(a), half, segs, max_range)
