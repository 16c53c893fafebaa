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
from typing import NamedTuple

import numpy as np
from numba import njit

from wallfollow.world.geometry import wedge_distance
from wallfollow.world.sensors import N_RING, RING_STEP, Readings, SensorParams

N_SECTORS = 16
SECTOR_WIDTH = 2.0 * math.pi / N_SECTORS  # [rad] 22.5°
NEAR_EXACT = 0.5  # [m] cells closer than this get their bearing from the robot by atan2 (error < 2° beyond)


class GridParams(NamedTuple):
    """The grid's constants as the compiled kernels read them (:meth:`GridSpec.kernel_params`)."""

    cell: float  # [m] side of a cell
    log_odds_free: float  # added to the cells a reading passes through (< 0)
    log_odds_occupied: float  # added to the cells at a return (> 0)
    clamp: float  # log-odds are kept within ±clamp
    half_extent: float  # [m] from the grid centre to its edge


class GridArrays(NamedTuple):
    """The occupancy grid as the compiled kernels take it, one argument (:meth:`GridSpec.kernel_arrays`).

    The arrays are updated in place: hold on to them, never rebind them.
    """

    log_odds: np.ndarray  # (n, n) float64 log-odds l, [i along x, j along y]; 0 = unknown
    origin: np.ndarray  # (2,) int64 world index of the centre cell (the one the robot is in)
    scratch: np.ndarray  # (n, n) float64 work space of grid_shift
    offsets: np.ndarray  # (6, n, n) float64 GridSpec.offsets(), constant
    params: GridParams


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

    def kernel_params(self) -> GridParams:
        return GridParams(
            cell=float(self.cell),
            log_odds_free=float(self.log_odds_free),
            log_odds_occupied=float(self.log_odds_occupied),
            clamp=float(self.clamp),
            half_extent=float(self.half_extent),
        )

    def kernel_arrays(self) -> GridArrays:
        """A fresh grid (every cell unknown, origin at world cell (0, 0)) for the kernels."""
        n = self.size
        return GridArrays(
            log_odds=np.zeros((n, n), dtype=np.float64),
            origin=np.zeros(2, dtype=np.int64),
            scratch=np.zeros((n, n), dtype=np.float64),
            offsets=self.offsets(),
            params=self.kernel_params(),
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
def grid_centre(grid: GridArrays) -> tuple[float, float]:
    """The world position [m] of the centre of the grid's centre cell."""
    h = grid.params.cell
    return (grid.origin[0] + 0.5) * h, (grid.origin[1] + 0.5) * h


@njit(cache=True)
def grid_mark(grid: GridArrays, px: float, py: float) -> None:
    """Mark the cell containing the world point (px, py) [m] as occupied for sure (a bumper contact)."""
    h = grid.params.cell
    cx, cy = grid_centre(grid)
    n = grid.log_odds.shape[0]
    c = n // 2
    i = math.floor((px - cx) / h + 0.5) + c
    j = math.floor((py - cy) / h + 0.5) + c
    if 0 <= i < n and 0 <= j < n:
        grid.log_odds[i, j] = grid.params.clamp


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
    grid: GridArrays,
    x: float,
    y: float,
    heading: float,
    radius: float,
    readings: Readings,
    sensors: SensorParams,
    sectors: np.ndarray,
) -> None:
    """Integrate one reading of both rings (ranges from the centre [m]) into the grid, the inverse sensor
    model of environment.md note 6, and write the 16 sector distances dist_i [m] (paper, section 4).

    (x [m], y [m], heading [rad]) is the robot's pose, ``radius`` [m] its body's; ``sensors`` gives the
    rings' maximum ranges and the sonar's cone.
    """
    params = grid.params
    h = params.cell
    l_free = params.log_odds_free
    l_occ = params.log_odds_occupied
    l_max = params.clamp
    half = params.half_extent
    log_odds = grid.log_odds
    off = grid.offsets
    sonar = readings.sonar
    infrared = readings.infrared
    sonar_max = sensors.sonar_max
    ir_max = sensors.ir_max
    half_cone = sensors.sonar_half_cone
    cx, cy = grid_centre(grid)
    band = 0.5 * h  # [m] half-width of the occupied band at a return
    ir_lateral = 0.5 * h  # [m] an infrared ray updates cells whose centre is this close to it
    ox = x - cx
    oy = y - cy
    for s in range(N_SECTORS):
        a = heading + s * SECTOR_WIDTH
        sectors[s] = _edge_distance(ox, oy, math.cos(a), math.sin(a), half)
    n = log_odds.shape[0]
    inv_step = 1.0 / RING_STEP
    ir_reach = ir_max + band
    for i in range(n):
        for j in range(n):
            dx = off[0, i, j] - ox
            dy = off[1, i, j] - oy
            rho = math.sqrt(dx * dx + dy * dy)  # [m] cell centre to robot centre
            if rho < radius:
                log_odds[i, j] = -l_max  # under the body: free for sure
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
            lv = _inverse_model(log_odds[i, j], rho, sonar[k], sonar_max, band, l_free, l_occ * (1.0 - q * q))
            if rho <= ir_reach:
                if rho * abs(dev) <= ir_lateral:
                    lv = _inverse_model(lv, rho, infrared[k], ir_max, band, l_free, l_occ)
            if lv > l_max:
                lv = l_max
            elif lv < -l_max:
                lv = -l_max
            log_odds[i, j] = lv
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
