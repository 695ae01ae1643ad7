"""The bands around each video frame that tell a viewer what they are watching.

Above the simulator's picture: what the user typed, the simulated time, and what the swarm is
doing now (which formation, or that the object robot is first moving to where the shape fits).
Below it: the key to the robot colours and the target mark. They are bands, not drawn over the
scene, so that they hide no robot near a wall; the frame keeps the size asked for and the scene
gets what the bands leave (:func:`scene_size`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from nlswarm_mj.sim import overlay

BAND_COLOR = (24, 26, 32)
"""Background of both bands."""
TITLE_COLOR = (255, 255, 255)
STATUS_COLOR = (255, 214, 102)
"""What the swarm is doing, in amber: it changes during the episode, the title does not."""
KEY_COLOR = (225, 225, 225)
KEY_ORDER = ("holonomic", "tank", "bicycle")


def text_size(width: int) -> int:
    """Font size (px) of the bands for a frame ``width`` px wide (15 px at 480)."""
    return max(10, round(width / 32))


def _even(n: float) -> int:
    return int(np.ceil(n / 2.0) * 2)


def bands(width: int) -> tuple[int, int]:
    """Heights (px, even so that mp4 frames stay even) of the header and the footer band."""
    size = text_size(width)
    return _even(2 * (size + 5) + 6), _even(size + 11)


def scene_size(render_size: tuple[int, int]) -> tuple[int, int]:
    """Width and height (px) of the simulator's picture inside a frame of ``render_size``.

    Raises:
        ValueError: a frame too small to hold the bands and a picture.
    """
    width, height = render_size
    header, footer = bands(width)
    if height - header - footer < 16:
        raise ValueError(
            f"a {width}×{height} px frame leaves no room for the picture under the caption and "
            f"above the key ({header + footer} px); use a frame at least {header + footer + 16} px tall"
        )
    return width, height - header - footer


def _fit(draw: ImageDraw.ImageDraw, text: str, size: int, room: float, bold: bool) -> str:
    """``text``, cut with an ellipsis where it is wider than ``room`` px."""
    font = overlay.font(size, bold)
    if draw.textlength(text, font=font) <= room:
        return text
    while text and draw.textlength(text + "…", font=font) > room:
        text = text[:-1]
    return text.rstrip() + "…"


def compose(
    scene: NDArray[np.uint8],
    title: str,
    status: str,
    time_s: float,
    agent_types: Sequence[str],
) -> NDArray[np.uint8]:
    """The video frame: header (title, clock, status), ``scene``, footer (the colour key).

    Args:
        scene: the simulator's picture, H×W×3 uint8, :func:`scene_size` of the frame.
        title: what the user typed.
        status: what the swarm is doing now.
        time_s: simulated time (s).
        agent_types: the swarm's types; the key shows each one present.

    Returns:
        A uint8 frame, W wide and H plus both bands tall.
    """
    height, width = scene.shape[:2]
    header, footer = bands(width)
    frame = Image.new("RGB", (width, header + height + footer), BAND_COLOR)
    frame.paste(Image.fromarray(scene), (0, header))
    draw = ImageDraw.Draw(frame)
    size = text_size(width)
    pad = max(4, size // 2)
    clock = f"t = {time_s:.1f} s"
    clock_w = draw.textlength(clock, font=overlay.font(size, True))
    line = size + 5
    draw.text((width - pad, 3 + line / 2), clock, fill=TITLE_COLOR, font=overlay.font(size, True),
              anchor="rm")  # fmt: skip
    shown = _fit(draw, f"“{title}”", size, width - 3 * pad - clock_w, True)
    draw.text((pad, 3 + line / 2), shown, fill=TITLE_COLOR, font=overlay.font(size, True),
              anchor="lm")  # fmt: skip
    draw.text((pad, 3 + 1.5 * line), _fit(draw, status, size, width - 2 * pad, False),
              fill=STATUS_COLOR, font=overlay.font(size, False), anchor="lm")  # fmt: skip
    _draw_key(draw, agent_types, size, pad, header + height + footer / 2)
    return np.array(frame)


def _draw_key(
    draw: ImageDraw.ImageDraw, agent_types: Sequence[str], size: int, pad: int, row: float
) -> None:
    """A disc in its colour and the name of each robot type present, then the target's ×."""
    font = overlay.font(size, False)
    x = float(pad)
    r = size * 0.4
    for kind in (k for k in KEY_ORDER if k in set(agent_types)):
        draw.ellipse([x, row - r, x + 2 * r, row + r], fill=overlay.AGENT_COLORS[kind])
        x += 2 * r + size * 0.35
        draw.text((x, row), kind, fill=KEY_COLOR, font=font, anchor="lm")
        x += draw.textlength(kind, font=font) + size
    a = r * 0.85
    for dy in (-a, a):
        draw.line([(x + r - a, row - dy), (x + r + a, row + dy)], fill=KEY_COLOR, width=2)
    x += 2 * r + size * 0.35
    draw.text((x, row), "target", fill=KEY_COLOR, font=font, anchor="lm")
