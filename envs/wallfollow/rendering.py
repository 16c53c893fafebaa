"""Top-view rendering of the wall-following world with pygame (the ``render`` extra).

pygame is imported here only, inside functions: ``import wallfollow`` never needs it. Drawing uses an
offscreen Surface, so ``rgb_array`` needs no display; only ``render_mode="human"`` opens a window.

Every picture carries its key: the side panel holds the robot's local occupancy grid (captioned) and a
legend of what is drawn (path, lane band, sonar and infrared returns as crosses, failure points as
rings, robot, obstacles, and the map units' colours when points are drawn), and a 1 m scale bar sits
under the arena. A ``title`` (or :func:`caption`) puts a title line (what the picture shows, a step
number) above a picture.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from wallfollow.world.geometry import nearest_distances, points_in_polygon

if TYPE_CHECKING:
    from wallfollow.env import WallFollowingEnv
    from wallfollow.world.arena import Arena

PIXELS_PER_M = 80.0  # [px/m]
MARGIN = 20  # [px]
GRID_CELL_PX = 4  # [px] per grid cell in the inset
INSET_PX = 33 * GRID_CELL_PX  # [px]
BACKGROUND = (255, 255, 255)
WALL = (30, 30, 30)
OBSTACLE_FILL = (150, 120, 90)
OUTSIDE = (200, 200, 200)
LANE = (215, 235, 215)
ROBOT = (40, 90, 200)
HEADING = (250, 250, 250)
SONAR = (220, 60, 60)
INFRARED = (240, 160, 0)
PATH = (60, 60, 200)
FAILURE = (200, 0, 200)  # a ring: never taken for a sonar cross or a map unit's dot
FAILURE_RING_PX = 6  # [px] the ring's radius
TEXT = (20, 20, 20)
FONT_PX = 16  # [px] pygame's default font at this size: about 6 px per character
LINE_PX = 16  # [px] one legend entry
CAPTION_PX = 22  # [px] the title strip of caption()
LEGEND_ROWS = 9  # [entries] at most: the panel's height is kept for them


def _pygame():
    try:
        import pygame
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "rendering the wall-following world needs pygame: install the 'render' extra, "
            "e.g. pip install 'sb3-cq[render]'"
        ) from exc
    return pygame


class TopView:
    """Draws an arena and a robot's state as an (H, W, 3) uint8 image, north up.

    :param arena: the arena to draw
    :param r_minus: the lane's inner edge [m]
    :param r_plus: the lane's outer edge [m]
    :param pixels_per_m: scale [px/m]
    """

    def __init__(self, arena: Arena, r_minus: float, r_plus: float, pixels_per_m: float = PIXELS_PER_M):
        self.arena = arena
        self.scale = float(pixels_per_m)
        x0, y0, x1, y1 = arena.bounds
        self.x0 = x0
        self.y1 = y1
        # the arena, plus a side panel for the grid inset, its caption and the legend
        self.width = math.ceil((x1 - x0) * self.scale) + 3 * MARGIN + INSET_PX
        panel = INSET_PX + 2 * LINE_PX + MARGIN // 2 + LEGEND_ROWS * LINE_PX
        self.height = max(math.ceil((y1 - y0) * self.scale) + 2 * MARGIN, panel + 2 * MARGIN)
        self._background = self._draw_background(r_minus, r_plus)

    def to_px(self, x: float, y: float) -> tuple[int, int]:
        """World point [m] → pixel (column, row)."""
        return (
            round(MARGIN + (x - self.x0) * self.scale),
            round(MARGIN + (self.y1 - y) * self.scale),
        )

    def _draw_background(self, r_minus: float, r_plus: float) -> np.ndarray:
        """The static layer: outside grey, the lane band shaded, walls and obstacles."""
        img = np.empty((self.height, self.width, 3), dtype=np.uint8)
        img[:] = OUTSIDE
        cols = np.arange(self.width)
        rows = np.arange(self.height)
        xs = self.x0 + (cols + 0.5 - MARGIN) / self.scale
        ys = self.y1 - (rows + 0.5 - MARGIN) / self.scale
        gx, gy = np.meshgrid(xs, ys)
        free = self.arena.is_free(gx.ravel(), gy.ravel()).reshape(gx.shape)
        img[free] = BACKGROUND
        # the lane band: free pixels whose clearance lies in (r−, r+)
        d = nearest_distances(gx.ravel(), gy.ravel(), self.arena.segments).reshape(gx.shape)
        img[free & (d > r_minus) & (d < r_plus)] = LANE
        for o in self.arena.obstacles:
            mask = points_in_polygon(gx.ravel(), gy.ravel(), o.polygon).reshape(gx.shape)
            img[mask] = OBSTACLE_FILL
        return img

    def draw(
        self,
        env: WallFollowingEnv | None = None,
        paths: list[np.ndarray] | None = None,
        points: list[tuple[np.ndarray, tuple[int, int, int]]] | None = None,
        grid_inset: bool = True,
        failures: np.ndarray | None = None,
        title: str | None = None,
    ) -> np.ndarray:
        """The picture: background, ``paths`` (polylines [m]), ``points`` ((N, 2) [m], colour),
        ``failures`` (rings), and, with ``env``, the robot, its heading, its sonar and infrared returns
        and its local grid as an inset; the legend and the scale bar; ``title`` above it all.

        :param env: the env whose robot, sensor returns and grid to draw (None: the arena only)
        :param paths: polylines, (N, 2) arrays [m]
        :param points: coloured point sets, ``[((N, 2) array [m], (r, g, b)), ...]`` (the map's units)
        :param grid_inset: draw the robot's local grid in the side panel (``sensing="grid"`` only)
        :param failures: (K, 2) failure points [m], each drawn as a ring (:data:`FAILURE`), with a legend
            entry when there is at least one; the env's ``info["pose"]`` on a failure step, the point the
            robot backed off to
        :param title: a title line above the picture (:func:`caption`); None: no title strip
        :return: an (H, W, 3) uint8 picture, H larger by :data:`CAPTION_PX` with a title
        """
        pygame = _pygame()
        surf = pygame.surfarray.make_surface(np.ascontiguousarray(self._background.transpose(1, 0, 2)))
        for poly in self.arena.polygons:
            pygame.draw.lines(surf, WALL, True, [self.to_px(x, y) for x, y in poly[:-1]], 2)
        for path in paths or []:
            path = np.asarray(path, dtype=float)
            if len(path) >= 2:
                pygame.draw.lines(surf, PATH, False, [self.to_px(x, y) for x, y in path], 2)
        for pts, colour in points or []:
            for x, y in np.asarray(pts, dtype=float).reshape(-1, 2):
                pygame.draw.circle(surf, tuple(int(c) for c in colour), self.to_px(x, y), 3)
        failures = np.zeros((0, 2)) if failures is None else np.asarray(failures, dtype=float).reshape(-1, 2)
        for x, y in failures:
            pygame.draw.circle(surf, FAILURE, self.to_px(x, y), FAILURE_RING_PX, 2)
        if env is not None:
            self._draw_robot(pygame, surf, env)
            if grid_inset and env.sensing == "grid":
                self._draw_grid(pygame, surf, env)
        self._draw_legend(
            pygame, surf, env, with_path=bool(paths), points=points, with_failures=len(failures) > 0
        )
        self._draw_scale_bar(pygame, surf)
        image = np.ascontiguousarray(pygame.surfarray.array3d(surf).transpose(1, 0, 2))
        return image if title is None else caption(image, title)

    def _panel_x(self) -> int:
        return self.width - INSET_PX - MARGIN

    def _draw_legend(
        self,
        pygame: Any,
        surf: Any,
        env: WallFollowingEnv | None,
        with_path: bool,
        points: list[tuple[np.ndarray, tuple[int, int, int]]] | None,
        with_failures: bool = False,
    ) -> None:
        """The key of the picture, in the side panel under the grid inset: one entry per kind of mark."""
        font = _font(pygame)
        x, y = self._panel_x(), MARGIN + INSET_PX + 2 * LINE_PX + MARGIN // 2
        entries: list[tuple[str, Any]] = []
        if with_path:
            entries.append(("path", lambda cx, cy: _dash(pygame, surf, PATH, cx, cy)))
        entries.append(("lane r- < r < r+", lambda cx, cy: _swatch(pygame, surf, LANE, cx, cy)))
        if self.arena.obstacles:
            entries.append(("obstacle", lambda cx, cy: _swatch(pygame, surf, OBSTACLE_FILL, cx, cy)))
        if env is not None:
            entries.append(("robot, heading", lambda cx, cy: pygame.draw.circle(surf, ROBOT, (cx, cy), 5)))
            if env.sensing == "grid":
                entries.append(("sonar return", lambda cx, cy: _cross(pygame, surf, SONAR, (cx, cy))))
                entries.append(("infrared return", lambda cx, cy: _cross(pygame, surf, INFRARED, (cx, cy))))
        if with_failures:
            ring = lambda cx, cy: pygame.draw.circle(surf, FAILURE, (cx, cy), FAILURE_RING_PX, 2)  # noqa: E731
            entries.append(("failure (backed off)", ring))
        if points:
            colours = [tuple(int(c) for c in colour) for _, colour in points][-3:]

            def units(cx: int, cy: int) -> None:
                for k, colour in enumerate(colours):
                    pygame.draw.circle(surf, colour, (cx - 5 + 5 * k, cy), 3)

            entries.append(("map unit in charge", units))
            if any(len(set(colour)) == 1 for _, colour in points):  # grey sets: the units not highlighted
                entries.append(("(grey: other units)", None))
        for row, (label, mark) in enumerate(entries[:LEGEND_ROWS]):
            cy = y + row * LINE_PX + LINE_PX // 2
            if mark is not None:
                mark(x + 8, cy)
            surf.blit(font.render(label, True, TEXT), (x + 20, cy - 6))

    def _draw_scale_bar(self, pygame: Any, surf: Any) -> None:
        """A 1 m bar with end ticks, under the arena's south-west corner."""
        font = _font(pygame)
        x0, y = MARGIN, self.height - MARGIN // 2 - 2
        x1 = x0 + round(self.scale)  # 1 m
        pygame.draw.line(surf, TEXT, (x0, y), (x1, y), 2)
        for x in (x0, x1):
            pygame.draw.line(surf, TEXT, (x, y - 4), (x, y + 2), 2)
        surf.blit(font.render("1 m", True, TEXT), (x1 + 6, y - 7))

    def _draw_robot(self, pygame: Any, surf: Any, env: WallFollowingEnv) -> None:
        x, y, h = (float(v) for v in env.pose)
        if env.sensing == "grid":
            from wallfollow.world.sensors import N_RING, RING_STEP

            for k in range(N_RING):
                a = h + k * RING_STEP
                for rng, cap, colour in (
                    (env.sonar[k], env._robot.sensors.sonar_max, SONAR),
                    (env.infrared[k], env._robot.sensors.ir_max, INFRARED),
                ):
                    if rng < cap:
                        # a cross, so that a return is never taken for a dot of the map's units
                        _cross(pygame, surf, colour, self.to_px(x + rng * math.cos(a), y + rng * math.sin(a)))
        centre = self.to_px(x, y)
        pygame.draw.circle(surf, ROBOT, centre, max(2, round(env.robot.radius * self.scale)))
        tip = self.to_px(x + env.robot.radius * math.cos(h), y + env.robot.radius * math.sin(h))
        pygame.draw.line(surf, HEADING, centre, tip, 3)

    def _draw_grid(self, pygame: Any, surf: Any, env: WallFollowingEnv) -> None:
        """The local grid (darker = more occupied), north up, in the side panel."""
        lv = env.grid  # [i along x, j along y]
        p = 1.0 / (1.0 + np.exp(-lv))
        shade = (255 * (1.0 - p)).astype(np.uint8)
        img = np.repeat(shade[:, ::-1, None], 3, axis=2)  # pygame surfaces are [x, y] with y down
        cell_px = GRID_CELL_PX
        img = np.repeat(np.repeat(img, cell_px, axis=0), cell_px, axis=1)
        inset = pygame.surfarray.make_surface(np.ascontiguousarray(img))
        w = inset.get_width()
        pos = (self.width - w - MARGIN, MARGIN)
        surf.blit(inset, pos)
        pygame.draw.rect(surf, WALL, (*pos, w, w), 1)
        c = lv.shape[0] // 2
        pygame.draw.circle(surf, ROBOT, (pos[0] + c * cell_px + 2, pos[1] + c * cell_px + 2), 3)
        font = _font(pygame)
        side = lv.shape[0] * env.grid_spec.cell  # [m]
        for row, line in enumerate((f"robot's grid, {side:.2f} m", "dark = occupied")):
            surf.blit(font.render(line, True, TEXT), (pos[0], pos[1] + w + 4 + row * LINE_PX))


def _cross(pygame: Any, surf: Any, colour: tuple[int, int, int], centre: tuple[int, int]) -> None:
    cx, cy = centre
    pygame.draw.line(surf, colour, (cx - 3, cy - 3), (cx + 3, cy + 3), 2)
    pygame.draw.line(surf, colour, (cx - 3, cy + 3), (cx + 3, cy - 3), 2)


def _dash(pygame: Any, surf: Any, colour: tuple[int, int, int], cx: int, cy: int) -> None:
    pygame.draw.line(surf, colour, (cx - 6, cy), (cx + 6, cy), 2)


def _swatch(pygame: Any, surf: Any, colour: tuple[int, int, int], cx: int, cy: int) -> None:
    pygame.draw.rect(surf, colour, (cx - 6, cy - 5, 12, 10))
    pygame.draw.rect(surf, OUTSIDE, (cx - 6, cy - 5, 12, 10), 1)


def _font(pygame: Any) -> Any:
    """pygame's default font (it ships with pygame: no system font needed) at :data:`FONT_PX`."""
    if not pygame.font.get_init():
        pygame.font.init()
    return pygame.font.Font(None, FONT_PX)


def caption(image: np.ndarray, text: str) -> np.ndarray:
    """The picture with a title line above it (a white strip of :data:`CAPTION_PX`).

    :param image: an (H, W, 3) uint8 picture
    :param text: the title, e.g. ``"ContinuousActionQ, seed 0: step 120"``
    :return: an (H + CAPTION_PX, W, 3) uint8 picture
    """
    pygame = _pygame()
    strip = pygame.Surface((image.shape[1], CAPTION_PX))
    strip.fill(BACKGROUND)
    font = _font(pygame)
    strip.blit(font.render(text, True, TEXT), (MARGIN, (CAPTION_PX - 11) // 2))
    top = np.ascontiguousarray(pygame.surfarray.array3d(strip).transpose(1, 0, 2))
    return np.concatenate([top, np.asarray(image, dtype=np.uint8)[..., :3]], axis=0)


def show_frame(frame: np.ndarray, window: Any, clock: Any, fps: int) -> tuple[Any, Any]:
    """Show a frame in a pygame window (render_mode="human"), opening it on the first call."""
    pygame = _pygame()
    if window is None:
        pygame.display.init()  # the display only: no audio, no other subsystem
        window = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
        pygame.display.set_caption("wallfollow")
        clock = pygame.time.Clock()
    pygame.event.pump()
    window.blit(pygame.surfarray.make_surface(frame.transpose(1, 0, 2)), (0, 0))
    pygame.display.flip()
    clock.tick(fps)
    return window, clock


def close_window() -> None:
    """Close the human-mode window."""
    pygame = _pygame()
    pygame.display.quit()
