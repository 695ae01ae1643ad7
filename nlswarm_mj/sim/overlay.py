"""What the simulators draw over a rendered scene, and where: robot labels, targets and trails.

Both backends use it, so their pictures look alike: the MuJoCo backend draws these marks over
its physics picture (top-down or perspective), the kinematic backend draws its whole top-down
picture with it. Drawing is Pillow's (anti-aliased shapes, a TrueType font: DejaVu Sans, which
matplotlib ships); what is ours is the geometry: a :class:`Projection` maps world points to
pixels, and the marks are placed in the world (a target's × lies flat on the floor), so they
land right under either camera.

Pixel coordinates are floats (column, row; row 0 at the top). The top-down view
(:func:`top_view`, :func:`world_to_pixel`) maps the square arena (centred on the origin, +x right,
+y up) onto the image centre, so that the arena plus ``margin`` metres on each side fills the
shorter image side.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image, ImageDraw, ImageFont

Color = tuple[int, int, int]

AGENT_COLORS: dict[str, Color] = {
    "holonomic": (38, 89, 230),
    "tank": (242, 128, 26),
    "bicycle": (38, 191, 64),
}
"""Body colour of each agent type (the MJCF materials' rgba): holonomic blue, tank orange, bicycle green."""

TOP_VIEW_MARGIN = 0.3
"""World margin (m) shown beyond each wall in the top-down views (the arena camera's extent)."""

TARGET_ARM = 0.15
"""Half-length (m, on the floor) of each arm of a target's × marker."""

_FONT_DIR = Path(matplotlib.get_data_path()) / "fonts" / "ttf"


@functools.lru_cache(maxsize=32)
def font(size: int, bold: bool = True) -> ImageFont.FreeTypeFont:
    """DejaVu Sans at ``size`` px (Pillow's built-in font where matplotlib's file is missing)."""
    path = _FONT_DIR / ("DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf")
    if path.is_file():
        return ImageFont.truetype(str(path), size)
    return ImageFont.load_default(size)


def label_size(height: int) -> int:
    """Font size (px) of the robot labels in a scene ``height`` px tall: readable at 240 px."""
    return max(12, round(height / 30))


@dataclass(frozen=True)
class Projection:
    """A camera's map from world points (m) to pixels, as OpenGL draws them.

    The camera sits at ``position`` looking along ``forward`` with ``up`` the image's up; the
    view window is [left, right] × [bottom, top] at distance ``near`` (perspective) or the
    world box seen (orthographic), both in camera coordinates.
    """

    position: NDArray[np.float64]
    forward: NDArray[np.float64]
    up: NDArray[np.float64]
    left: float
    right: float
    bottom: float
    top: float
    near: float
    orthographic: bool
    width: int
    height: int

    def __call__(self, xyz: ArrayLike) -> NDArray[np.float64]:
        """Pixel (column, row) of world points (..., 3) or floor points (..., 2: z = 0); NaN for
        points at or behind the camera."""
        p = np.asarray(xyz, dtype=np.float64)
        if p.shape[-1] == 2:
            p = np.concatenate([p, np.zeros(p.shape[:-1] + (1,))], axis=-1)
        v = p - self.position
        side = np.cross(self.forward, self.up)
        x, y, depth = v @ side, v @ self.up, v @ self.forward
        if not self.orthographic:
            with np.errstate(divide="ignore", invalid="ignore"):
                ahead = np.where(depth > 1e-9, self.near / depth, np.nan)
            x, y = x * ahead, y * ahead
        col = (x - self.left) / (self.right - self.left) * self.width
        row = (self.top - y) / (self.top - self.bottom) * self.height
        return np.stack([col, row], axis=-1)


def top_view(
    arena_size: float, width: int, height: int, margin: float = TOP_VIEW_MARGIN
) -> Projection:
    """The top-down orthographic view: the same map as :func:`world_to_pixel`, for any z."""
    scale = pixels_per_metre(arena_size, width, height, margin)
    half_w, half_h = width / (2.0 * scale), height / (2.0 * scale)
    return Projection(
        position=np.array([0.0, 0.0, 100.0]), forward=np.array([0.0, 0.0, -1.0]),
        up=np.array([0.0, 1.0, 0.0]), left=-half_w, right=half_w, bottom=-half_h, top=half_h,
        near=1.0, orthographic=True, width=width, height=height,
    )  # fmt: skip


def world_to_pixel(
    xy: ArrayLike, arena_size: float, width: int, height: int, margin: float = 0.0
) -> NDArray[np.float64]:
    """Map world points (m) to pixel coordinates of the top-down view.

    The square ``arena_size + 2*margin`` fills the shorter image side, centred; +x goes right and
    +y goes up (towards row 0), so "top" in a command is the top of the picture.

    Args:
        xy: one point (2,) or many (..., 2), metres.
        arena_size: side of the square arena (m).
        width: image width (px).
        height: image height (px).
        margin: extra world distance (m) shown beyond each wall.

    Returns:
        Array of the same leading shape with (x_px, y_px) floats; x_px is the column, y_px the row.

    Raises:
        ValueError: non-positive arena or image size, or a negative margin.
    """
    pts = np.asarray(xy, dtype=np.float64)
    scale = pixels_per_metre(arena_size, width, height, margin)
    out = np.empty_like(pts)
    out[..., 0] = width / 2.0 + pts[..., 0] * scale
    out[..., 1] = height / 2.0 - pts[..., 1] * scale
    return out


def pixels_per_metre(arena_size: float, width: int, height: int, margin: float = 0.0) -> float:
    """Scale of the top-down view (px/m), as used by :func:`world_to_pixel`.

    Raises:
        ValueError: non-positive arena or image size, or a negative margin.
    """
    if arena_size <= 0 or width <= 0 or height <= 0 or margin < 0:
        raise ValueError(
            f"need arena_size > 0 m, width/height > 0 px, margin >= 0 m; "
            f"got arena_size={arena_size}, width={width}, height={height}, margin={margin}"
        )
    return min(width, height) / (arena_size + 2.0 * margin)


def pale(color: Color, amount: float = 0.45) -> Color:
    """``color`` mixed with ``amount`` of white (trails: the path, quieter than the robot)."""
    return tuple(int(round((1.0 - amount) * c + amount * 255)) for c in color)  # type: ignore[return-value]


def _runs(points: NDArray[np.float64]) -> list[list[tuple[float, float]]]:
    """The finite stretches of a K×2 pixel polyline (NaN points break it)."""
    ok = np.isfinite(points).all(axis=1)
    runs, current = [], []
    for point, good in zip(points.tolist(), ok):
        if good:
            current.append(tuple(point))
        elif current:
            runs.append(current)
            current = []
    if current:
        runs.append(current)
    return runs


def draw_floor_marks(
    draw: ImageDraw.ImageDraw,
    project: Projection,
    agent_types: Sequence[str],
    targets: NDArray[np.float64] | None = None,
    trails: Sequence[NDArray[np.float64]] | None = None,
) -> None:
    """Each robot's trail and its target's × (flat on the floor), in its type's colour.

    Args:
        draw: where to draw (the scene's image).
        project: the camera that made the scene.
        agent_types: one type per robot.
        targets: N×2 targets (m), NaN rows skipped; None for none.
        trails: one K×2 path (m) per robot, or None.
    """
    width = max(1, round(project.height / 160))
    if trails is not None:
        for trail, kind in zip(trails, agent_types):
            for run in _runs(project(np.asarray(trail, dtype=np.float64).reshape(-1, 2))):
                if len(run) > 1:
                    draw.line(run, fill=pale(AGENT_COLORS[kind]), width=width, joint="curve")
    if targets is not None:
        a = TARGET_ARM
        for target, kind in zip(np.asarray(targets, dtype=np.float64), agent_types):
            if np.isfinite(target).all():
                arms = project(target + np.array([[-a, -a], [a, a], [-a, a], [a, -a]]))
                for p, q in (arms[:2], arms[2:]):
                    draw.line([tuple(p), tuple(q)], fill=AGENT_COLORS[kind], width=width + 1)


def draw_labels(draw: ImageDraw.ImageDraw, project: Projection, label_at: ArrayLike) -> None:
    """Robot K's number K, white outlined in black, just above world point ``label_at[K]``
    (N×3, m): the top of its body under a perspective camera, the floor beside it (towards +y)
    from above, so that the label never hides the robot."""
    size = label_size(project.height)
    for k, (col, row) in enumerate(project(label_at)):
        if np.isfinite(col) and np.isfinite(row):
            draw_text(draw, (col, row - 1), str(k), size, anchor="md")


def draw_text(
    draw: ImageDraw.ImageDraw,
    xy: tuple[float, float],
    text: str,
    size: int,
    color: Color = (255, 255, 255),
    anchor: str = "mm",
    outline: Color | None = (0, 0, 0),
    bold: bool = True,
) -> None:
    """Write ``text`` at pixel ``xy`` in DejaVu Sans, ``size`` px, outlined so that it reads on
    any background (``anchor`` as Pillow's: "mm" centred, "md" centred above, "lm" left...)."""
    if outline is None:
        draw.text(xy, text, fill=color, font=font(size, bold), anchor=anchor)
        return
    outer, inner, (left, top) = _outlined_masks(text, size, anchor, bold)
    at = (round(xy[0]) + left, round(xy[1]) + top)
    draw.bitmap(at, outer, fill=outline)
    draw.bitmap(at, inner, fill=color)


@functools.lru_cache(maxsize=256)
def _outlined_masks(text: str, size: int, anchor: str, bold: bool) -> tuple[Image.Image, Image.Image, tuple[int, int]]:
    """The outline and the fill of an outlined text as two masks, and their offset from the
    anchor point. Rasterising a stroked glyph is most of a frame's drawing time (about 1.6 ms a
    label); the few texts a video shows (robot numbers) are rasterised once and stamped after."""
    face, stroke = font(size, bold), max(1, size // 7)
    left, top, right, bottom = face.getbbox(text, anchor=anchor, stroke_width=stroke)
    masks = []
    for stroke_fill in (255, 0):  # everything the text covers; then its fill alone
        mask = Image.new("L", (max(1, right - left), max(1, bottom - top)), 0)
        ImageDraw.Draw(mask).text((-left, -top), text, fill=255, font=face, anchor=anchor,
                                  stroke_width=stroke, stroke_fill=stroke_fill)  # fmt: skip
        masks.append(mask)
    return masks[0], masks[1], (left, top)


def draw_disc(draw: ImageDraw.ImageDraw, cx: float, cy: float, radius: float, color: Color) -> None:
    """Fill a disc of ``radius`` px centred on pixel (cx, cy)."""
    draw.ellipse([cx - radius, cy - radius, cx + radius, cy + radius], fill=color)
