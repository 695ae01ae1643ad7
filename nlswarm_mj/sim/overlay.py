"""Drawing on rendered frames in plain numpy: labels, discs, lines, markers, boxes.

Both renderers use it: the MuJoCo renderer to write each agent's number K, targets and trails
over the physics picture, and the kinematic backend to draw its whole picture. Keeping the
overlay in one module makes the two pictures look alike. Frames are uint8 H×W×3 arrays; every
function draws in place (clipped to the frame) and returns the frame for chaining.

Pixel coordinates are floats (x_px = column, y_px = row, row 0 at the top). The top-down view
maps the square arena (centred on the origin, +x right, +y up) onto the image centre, so that
the arena plus ``margin`` metres on each side fills the shorter image side.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Color = tuple[int, int, int]

AGENT_COLORS: dict[str, Color] = {
    "holonomic": (38, 89, 230),
    "tank": (242, 128, 26),
    "bicycle": (38, 191, 64),
}
"""Body colour of each agent type (the MJCF materials' rgba): holonomic blue, tank orange, bicycle green."""

TOP_VIEW_MARGIN = 0.3
"""World margin (m) shown beyond each wall in the top-down views (the arena camera's extent)."""

# 3×5 bitmap glyphs: five rows of three columns, "#" = ink. Enough for agent numbers, short
# words ("T", "K3", "ERR") and signs; letters render upper-case.
_GLYPH_ROWS: dict[str, tuple[str, str, str, str, str]] = {
    "0": ("###", "#.#", "#.#", "#.#", "###"),
    "1": (".#.", "##.", ".#.", ".#.", "###"),
    "2": ("###", "..#", "###", "#..", "###"),
    "3": ("###", "..#", ".##", "..#", "###"),
    "4": ("#.#", "#.#", "###", "..#", "..#"),
    "5": ("###", "#..", "###", "..#", "###"),
    "6": ("###", "#..", "###", "#.#", "###"),
    "7": ("###", "..#", ".#.", ".#.", ".#."),
    "8": ("###", "#.#", "###", "#.#", "###"),
    "9": ("###", "#.#", "###", "..#", "###"),
    "A": (".#.", "#.#", "###", "#.#", "#.#"),
    "B": ("##.", "#.#", "##.", "#.#", "##."),
    "C": (".##", "#..", "#..", "#..", ".##"),
    "D": ("##.", "#.#", "#.#", "#.#", "##."),
    "E": ("###", "#..", "##.", "#..", "###"),
    "F": ("###", "#..", "##.", "#..", "#.."),
    "G": (".##", "#..", "#.#", "#.#", ".##"),
    "H": ("#.#", "#.#", "###", "#.#", "#.#"),
    "I": ("###", ".#.", ".#.", ".#.", "###"),
    "J": ("..#", "..#", "..#", "#.#", ".#."),
    "K": ("#.#", "#.#", "##.", "#.#", "#.#"),
    "L": ("#..", "#..", "#..", "#..", "###"),
    "M": ("#.#", "###", "###", "#.#", "#.#"),
    "N": ("##.", "#.#", "#.#", "#.#", "#.#"),
    "O": (".#.", "#.#", "#.#", "#.#", ".#."),
    "P": ("##.", "#.#", "##.", "#..", "#.."),
    "Q": (".#.", "#.#", "#.#", "##.", ".##"),
    "R": ("##.", "#.#", "##.", "#.#", "#.#"),
    "S": (".##", "#..", ".#.", "..#", "##."),
    "T": ("###", ".#.", ".#.", ".#.", ".#."),
    "U": ("#.#", "#.#", "#.#", "#.#", "###"),
    "V": ("#.#", "#.#", "#.#", "#.#", ".#."),
    "W": ("#.#", "#.#", "###", "###", "#.#"),
    "X": ("#.#", "#.#", ".#.", "#.#", "#.#"),
    "Y": ("#.#", "#.#", ".#.", ".#.", ".#."),
    "Z": ("###", "..#", ".#.", "#..", "###"),
    " ": ("...", "...", "...", "...", "..."),
    "-": ("...", "...", "###", "...", "..."),
    "+": ("...", ".#.", "###", ".#.", "..."),
    ".": ("...", "...", "...", "...", ".#."),
    ":": ("...", ".#.", "...", ".#.", "..."),
    "_": ("...", "...", "...", "...", "###"),
    "#": ("#.#", "###", "#.#", "###", "#.#"),
    "/": ("..#", "..#", ".#.", "#..", "#.."),
    "=": ("...", "###", "...", "###", "..."),
    "%": ("#.#", "..#", ".#.", "#..", "#.#"),
}
GLYPH_WIDTH = 3
GLYPH_HEIGHT = 5
FONT_CHARACTERS: str = "".join(_GLYPH_ROWS)
"""Characters the bitmap font can draw (lower-case letters are drawn upper-case)."""

_GLYPHS: dict[str, NDArray[np.bool_]] = {
    ch: np.array([[c == "#" for c in row] for row in rows], dtype=bool)
    for ch, rows in _GLYPH_ROWS.items()
}


def _check_frame(frame: NDArray[np.uint8]) -> None:
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ValueError(
            f"frame must be a uint8 H×W×3 array, got dtype {frame.dtype} shape {frame.shape}"
        )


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
    if arena_size <= 0 or width <= 0 or height <= 0 or margin < 0:
        raise ValueError(
            f"need arena_size > 0 m, width/height > 0 px, margin >= 0 m; "
            f"got arena_size={arena_size}, width={width}, height={height}, margin={margin}"
        )
    pts = np.asarray(xy, dtype=np.float64)
    scale = pixels_per_metre(arena_size, width, height, margin)
    out = np.empty_like(pts)
    out[..., 0] = width / 2.0 + pts[..., 0] * scale
    out[..., 1] = height / 2.0 - pts[..., 1] * scale
    return out


def pixels_per_metre(arena_size: float, width: int, height: int, margin: float = 0.0) -> float:
    """Scale of the top-down view (px/m), as used by :func:`world_to_pixel`."""
    return min(width, height) / (arena_size + 2.0 * margin)


def _blend(
    frame: NDArray[np.uint8], rows: NDArray, cols: NDArray, color: Color, alpha: float
) -> None:
    """Paint pixels (rows, cols) with ``color``; alpha < 1 blends over what is there."""
    if rows.size == 0:
        return
    c = np.asarray(color, dtype=np.float64)
    if alpha >= 1.0:
        frame[rows, cols] = c.astype(np.uint8)
    else:
        old = frame[rows, cols].astype(np.float64)
        frame[rows, cols] = np.clip(old * (1.0 - alpha) + c * alpha, 0, 255).astype(np.uint8)


def _box_window(frame: NDArray[np.uint8], x0: float, y0: float, x1: float, y1: float):
    """Integer pixel window [r0, r1) × [c0, c1) covering a float box, clipped to the frame."""
    h, w = frame.shape[:2]
    c0, c1 = max(int(np.floor(x0)), 0), min(int(np.ceil(x1)) + 1, w)
    r0, r1 = max(int(np.floor(y0)), 0), min(int(np.ceil(y1)) + 1, h)
    return r0, r1, c0, c1


def _grid_around(
    frame: NDArray[np.uint8], cx: float, cy: float, reach: float
) -> tuple[NDArray[np.intp], NDArray[np.intp]] | None:
    """Row and column indices of the frame's pixels within ``reach`` px (a square) of (cx, cy)."""
    _check_frame(frame)
    r0, r1, c0, c1 = _box_window(frame, cx - reach, cy - reach, cx + reach, cy + reach)
    if r0 >= r1 or c0 >= c1:
        return None
    return tuple(np.mgrid[r0:r1, c0:c1])


def draw_disc(
    frame: NDArray[np.uint8], cx: float, cy: float, radius: float, color: Color, alpha: float = 1.0
) -> NDArray[np.uint8]:
    """Fill a disc of ``radius`` px centred on pixel (cx, cy)."""
    grid = _grid_around(frame, cx, cy, radius)
    if grid is None:
        return frame
    rr, cc = grid
    inside = (cc + 0.5 - cx) ** 2 + (rr + 0.5 - cy) ** 2 <= radius**2
    if not inside.any():  # a sub-pixel disc still shows as its centre pixel
        inside = (np.floor(cx) == cc) & (np.floor(cy) == rr)
    _blend(frame, rr[inside], cc[inside], color, alpha)
    return frame


def draw_ring(
    frame: NDArray[np.uint8],
    cx: float,
    cy: float,
    radius: float,
    color: Color,
    thickness: float = 1.0,
) -> NDArray[np.uint8]:
    """Draw a circle outline (``thickness`` px wide) of ``radius`` px centred on (cx, cy)."""
    grid = _grid_around(frame, cx, cy, radius + thickness / 2.0)
    if grid is None:
        return frame
    rr, cc = grid
    d = np.hypot(cc + 0.5 - cx, rr + 0.5 - cy)
    on = np.abs(d - radius) <= thickness / 2.0
    _blend(frame, rr[on], cc[on], color, 1.0)
    return frame


def draw_rect(
    frame: NDArray[np.uint8],
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    color: Color,
    alpha: float = 1.0,
) -> NDArray[np.uint8]:
    """Fill the axis-aligned pixel box between corners (x0, y0) and (x1, y1)."""
    _check_frame(frame)
    xa, xb = sorted((x0, x1))
    ya, yb = sorted((y0, y1))
    h, w = frame.shape[:2]
    c0, c1 = max(round(xa), 0), min(max(round(xb), round(xa) + 1), w)
    r0, r1 = max(round(ya), 0), min(max(round(yb), round(ya) + 1), h)
    if r0 >= r1 or c0 >= c1:
        return frame
    rr, cc = np.mgrid[r0:r1, c0:c1]
    _blend(frame, rr.ravel(), cc.ravel(), color, alpha)
    return frame


def draw_polyline(
    frame: NDArray[np.uint8],
    points_px: ArrayLike,
    color: Color,
    thickness: int = 1,
    alpha: float = 1.0,
) -> NDArray[np.uint8]:
    """Draw connected segments through K pixel points (K×2: x_px, y_px); NaN points break the line.

    Each segment is sampled twice per pixel, so rounding leaves no gaps; ``thickness`` stamps a
    square of that many pixels at every sample.
    """
    _check_frame(frame)
    pts = np.asarray(points_px, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        return frame
    if len(pts) == 1:
        pts = np.vstack([pts, pts])
    a, b = pts[:-1], pts[1:]
    ok = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
    a, b = a[ok], b[ok]
    if len(a) == 0:
        return frame
    n = np.maximum(np.ceil(2.0 * np.abs(b - a).max(axis=1)).astype(np.int64), 1) + 1
    seg = np.repeat(np.arange(len(a)), n)
    start = np.concatenate([[0], np.cumsum(n)[:-1]])
    t = (np.arange(n.sum()) - np.repeat(start, n)) / np.repeat(n - 1, n)
    samples = a[seg] + (b[seg] - a[seg]) * t[:, None]
    half = (max(int(thickness), 1) - 1) / 2.0
    offs = np.arange(-np.floor(half), np.ceil(half) + 1)
    ox, oy = np.meshgrid(offs, offs)
    cols = np.floor(samples[:, 0:1] + ox.ravel()[None, :]).astype(np.int64).ravel()
    rows = np.floor(samples[:, 1:2] + oy.ravel()[None, :]).astype(np.int64).ravel()
    h, w = frame.shape[:2]
    keep = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    flat = np.unique(rows[keep] * w + cols[keep])
    _blend(frame, flat // w, flat % w, color, alpha)
    return frame


def draw_line(
    frame: NDArray[np.uint8],
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    color: Color,
    thickness: int = 1,
) -> NDArray[np.uint8]:
    """Draw one straight segment from pixel (x0, y0) to (x1, y1)."""
    return draw_polyline(frame, [[x0, y0], [x1, y1]], color, thickness)


def _fill_polygon(frame: NDArray[np.uint8], poly: NDArray[np.float64], color: Color) -> None:
    """Fill a closed polygon (V×2 pixel points) by the even-odd rule over its bounding box."""
    r0, r1, c0, c1 = _box_window(frame, *poly.min(axis=0), *poly.max(axis=0))
    if r0 >= r1 or c0 >= c1:
        return
    rr, cc = np.mgrid[r0:r1, c0:c1]
    px, py = cc.ravel() + 0.5, rr.ravel() + 0.5
    inside = np.zeros(px.shape, dtype=bool)
    xa, ya = poly[:, 0], poly[:, 1]
    xb, yb = np.roll(xa, -1), np.roll(ya, -1)
    for i in range(len(poly)):  # V edges (10 for a star), each vectorised over all pixels
        crosses = (ya[i] > py) != (yb[i] > py)
        x_at = xa[i] + (py - ya[i]) * (xb[i] - xa[i]) / (yb[i] - ya[i] + 1e-300)
        inside ^= crosses & (px < x_at)
    _blend(frame, rr.ravel()[inside], cc.ravel()[inside], color, 1.0)


def draw_star(
    frame: NDArray[np.uint8], cx: float, cy: float, radius: float, color: Color, points: int = 5
) -> NDArray[np.uint8]:
    """Fill a star marker (``points`` tips, outer ``radius`` px, one tip up) centred on (cx, cy)."""
    _check_frame(frame)
    k = np.arange(2 * points)
    ang = np.pi / 2 + k * np.pi / points
    rad = np.where(k % 2 == 0, radius, radius * 0.45)
    poly = np.stack([cx + rad * np.cos(ang), cy - rad * np.sin(ang)], axis=1)
    _fill_polygon(frame, poly, color)
    return frame


def draw_cross(
    frame: NDArray[np.uint8], cx: float, cy: float, size: float, color: Color, thickness: int = 1
) -> NDArray[np.uint8]:
    """Draw an × marker whose arms reach ``size`` px from (cx, cy)."""
    draw_line(frame, cx - size, cy - size, cx + size, cy + size, color, thickness)
    return draw_line(frame, cx - size, cy + size, cx + size, cy - size, color, thickness)


def text_size(text: str, scale: int = 1) -> tuple[int, int]:
    """Width and height (px) that :func:`draw_label` needs for ``text`` at ``scale``."""
    if not text:
        return 0, 0
    return (len(text) * (GLYPH_WIDTH + 1) - 1) * scale, GLYPH_HEIGHT * scale


def draw_label(
    frame: NDArray[np.uint8],
    x_px: float,
    y_px: float,
    text: str,
    color: Color = (255, 255, 255),
    scale: int = 1,
    anchor: str = "center",
    background: Color | None = None,
) -> NDArray[np.uint8]:
    """Write ``text`` in the 3×5 bitmap font, each glyph pixel a ``scale``×``scale`` block.

    Args:
        frame: uint8 H×W×3 image, drawn in place.
        x_px: column of the anchor point.
        y_px: row of the anchor point.
        text: characters from :data:`FONT_CHARACTERS` (lower-case is drawn upper-case).
        color: RGB ink.
        scale: integer magnification (>= 1).
        anchor: ``"center"`` (text centred on the point) or ``"topleft"``.
        background: RGB of a one-glyph-pixel padded box behind the text, or None for none.

    Returns:
        The frame.

    Raises:
        ValueError: a character the font lacks, scale < 1, or an unknown anchor.
    """
    _check_frame(frame)
    if not isinstance(scale, int) or scale < 1:
        raise ValueError(f"scale must be a whole number >= 1, got {scale!r}")
    if anchor not in ("center", "topleft"):
        raise ValueError(f"anchor must be 'center' or 'topleft', got {anchor!r}")
    up = text.upper()
    missing = sorted({c for c in up if c not in _GLYPHS})
    if missing:
        raise ValueError(
            f"draw_label cannot draw {missing} in {text!r}; the font has {FONT_CHARACTERS!r}"
        )
    if not up:
        return frame
    tw, th = text_size(up, scale)
    left = round(x_px - tw / 2) if anchor == "center" else round(x_px)
    top = round(y_px - th / 2) if anchor == "center" else round(y_px)
    if background is not None:
        draw_rect(frame, left - scale, top - scale, left + tw + scale, top + th + scale, background)
    ink = np.zeros((th, tw), dtype=bool)
    for i, ch in enumerate(up):
        g = np.kron(_GLYPHS[ch], np.ones((scale, scale), dtype=bool))
        x = i * (GLYPH_WIDTH + 1) * scale
        ink[:, x : x + GLYPH_WIDTH * scale] = g
    rr, cc = np.nonzero(ink)
    rr, cc = rr + top, cc + left
    h, w = frame.shape[:2]
    keep = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
    _blend(frame, rr[keep], cc[keep], color, 1.0)
    return frame
