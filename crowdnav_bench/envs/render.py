"""Top-down RGB pictures of a world, its crowd and the robot (PIL, no display needed)."""

from __future__ import annotations

import colorsys

import numpy as np
from PIL import Image, ImageDraw

from crowdnav_bench.world.geometry import StaticGeometry
from crowdnav_bench.world.schema import Extent

BACKGROUND = (250, 250, 247)
WALL = (60, 60, 66)
UNMAPPED = (180, 95, 40)
PATH = (40, 120, 220)
ROUTE = (150, 150, 150)
GOAL = (30, 170, 60)
ROBOT = (220, 40, 40)
SCAN = (255, 140, 0)


def pedestrian_colour(index: int) -> tuple[int, int, int]:
    """A stable colour per pedestrian id (golden-ratio hue steps stay distinct)."""
    r, g, b = colorsys.hsv_to_rgb((index * 0.618033988749895) % 1.0, 0.55, 0.85)
    return int(r * 255), int(g * 255), int(b * 255)


class TopDownRenderer:
    """Draws frames at `pixels_per_metre`; the static layer is drawn once and reused."""

    def __init__(
        self,
        extent: Extent,
        geometry: StaticGeometry,
        unmapped: StaticGeometry | None = None,
        pixels_per_metre: float = 20.0,
        margin: float = 0.5,
    ):
        self.scale = pixels_per_metre
        self.x0, self.y1 = extent.xmin - margin, extent.ymax + margin
        self.size = (
            int(np.ceil((extent.width + 2 * margin) * self.scale)),
            int(np.ceil((extent.height + 2 * margin) * self.scale)),
        )
        self.background = Image.new("RGB", self.size, BACKGROUND)
        draw = ImageDraw.Draw(self.background)
        self._draw_static(draw, geometry, WALL)
        if unmapped is not None:
            self._draw_static(draw, unmapped, UNMAPPED)

    def px(self, points) -> list[tuple[float, float]]:
        """World (x, y) -> image pixels (y flipped so the picture is y-up)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        cols = (p[:, 0] - self.x0) * self.scale
        rows = (self.y1 - p[:, 1]) * self.scale
        return list(zip(cols.tolist(), rows.tolist(), strict=True))

    def _draw_static(self, draw: ImageDraw.ImageDraw, geometry: StaticGeometry, colour) -> None:
        for quad in geometry.polygons:
            draw.polygon(self.px(quad), fill=colour)
        for cx, cy, r in geometry.discs:
            self._circle(draw, (cx, cy), r, fill=colour)

    def _circle(self, draw, centre, radius, fill=None, outline=None, width=1) -> None:
        (cx, cy), r = self.px(centre)[0], radius * self.scale
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=fill, outline=outline, width=width)

    def frame(
        self,
        robot_pose,
        robot_radius: float,
        pedestrians: np.ndarray,
        pedestrian_radius: float,
        path: np.ndarray | None = None,
        goal=None,
        route: np.ndarray | None = None,
        scan_points: np.ndarray | None = None,
    ) -> np.ndarray:
        """One (H, W, 3) uint8 frame."""
        image = self.background.copy()
        draw = ImageDraw.Draw(image)
        if route is not None and len(route) > 1:
            draw.line(self.px(route), fill=ROUTE, width=1)
            for p in route:
                self._circle(draw, p, 0.15, outline=ROUTE, width=2)
        if path is not None and len(path) > 1:
            draw.line(self.px(path), fill=PATH, width=2)
        if goal is not None:
            self._circle(draw, goal, 0.5, outline=GOAL, width=3)
        if scan_points is not None and len(scan_points):
            for x, y in self.px(scan_points[::3]):
                draw.point((x, y), fill=SCAN)
        for i, p in enumerate(np.asarray(pedestrians).reshape(-1, 2)):
            self._circle(
                draw, p, pedestrian_radius, fill=pedestrian_colour(i), outline=(40, 40, 40)
            )
        x, y, yaw = robot_pose
        self._circle(draw, (x, y), robot_radius, fill=ROBOT)
        tip = (x + 2 * robot_radius * np.cos(yaw), y + 2 * robot_radius * np.sin(yaw))
        draw.line(self.px([(x, y), tip]), fill=(0, 0, 0), width=2)
        return np.asarray(image, dtype=np.uint8)
