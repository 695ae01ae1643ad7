"""The overlay: where world points land (top-down and perspective) and what the marks paint."""

import numpy as np
import pytest
from PIL import Image, ImageDraw

from nlswarm_mj.sim import overlay

GREY = (120, 120, 120)


def canvas(w: int = 160, h: int = 120) -> tuple[Image.Image, ImageDraw.ImageDraw]:
    image = Image.new("RGB", (w, h), GREY)
    return image, ImageDraw.Draw(image)


def test_world_to_pixel_puts_top_right_corner_at_top_right():
    px = overlay.world_to_pixel([[0.0, 0.0], [5.0, 5.0], [-5.0, -5.0]], 10.0, 320, 240)
    np.testing.assert_allclose(px, [[160, 120], [280, 0], [40, 240]])


def test_world_to_pixel_margin_shrinks_scale():
    assert overlay.pixels_per_metre(10.0, 320, 240, margin=1.0) == pytest.approx(20.0)
    with pytest.raises(ValueError, match="arena_size"):
        overlay.world_to_pixel([0, 0], 0.0, 320, 240)


def test_top_view_projection_is_world_to_pixel_at_any_height():
    project = overlay.top_view(10.0, 320, 240)
    xy = np.array([[0.0, 0.0], [4.0, -3.0], [-5.0, 5.0]])
    expected = overlay.world_to_pixel(xy, 10.0, 320, 240, overlay.TOP_VIEW_MARGIN)
    np.testing.assert_allclose(project(xy), expected)
    np.testing.assert_allclose(project(np.column_stack([xy, [0.3, 1.0, 2.0]])), expected)


def test_perspective_projection_shrinks_with_depth_and_drops_points_behind():
    # camera 10 m south of the origin at 1 m height, looking north (+y), image up = +z
    project = overlay.Projection(
        np.array([0.0, -10.0, 1.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]),
        -0.1, 0.1, -0.075, 0.075, 0.1, False, 320, 240,
    )  # fmt: skip
    np.testing.assert_allclose(project([0.0, 0.0, 1.0]), [160, 120])  # on the optical axis
    near, far = project([[1.0, -5.0, 1.0], [1.0, 10.0, 1.0]])  # 1 m right, 5 m and 20 m ahead
    np.testing.assert_allclose([near[0], far[0]], [160 + 32, 160 + 8])  # 1/depth: 4× nearer, 4× off
    assert project([0.0, 0.0, 2.0])[1] < 120  # higher is up the picture
    assert np.isnan(project([0.0, -20.0, 1.0])).all()  # behind the camera


def test_target_cross_and_trail_are_painted_in_the_robot_colour():
    image, draw = canvas()
    project = overlay.top_view(10.0, 160, 120)
    targets = np.array([[2.0, 1.0], [np.nan, np.nan]])
    trails = [np.array([[-4.0, -2.0], [0.0, -2.0]]), np.array([[-4.0, 3.0], [np.nan, np.nan]])]
    overlay.draw_floor_marks(draw, project, ["tank", "holonomic"], targets, trails)
    f = np.asarray(image)
    col, row = project(targets[0]).round().astype(int)
    assert tuple(f[row, col]) == overlay.AGENT_COLORS["tank"]  # the ×'s centre
    assert tuple(f[row + 1, col + 1]) == overlay.AGENT_COLORS["tank"]  # on its arm
    assert tuple(f[row, col + 3]) == GREY  # between its arms
    tc, tr = project([-2.0, -2.0]).round().astype(int)
    column = [tuple(c) for c in f[tr - 1 : tr + 2, tc]]  # the trail's middle, within a pixel
    assert overlay.pale(overlay.AGENT_COLORS["tank"]) in column
    painted = (f != GREY).any(axis=2)
    assert painted.sum() < 400  # a one-point trail and a NaN target drew nothing more


def test_label_is_written_just_above_its_point_large_enough_to_read():
    image, draw = canvas(480, 408)
    project = overlay.top_view(10.0, 480, 408)
    overlay.draw_labels(draw, project, np.array([[0.0, 0.0, 0.0], [3.0, -3.0, 0.0]]))
    f = np.asarray(image).astype(int)
    ink = (f != GREY).any(axis=2)
    for k, (col, row) in enumerate(project(np.array([[0.0, 0.0], [3.0, -3.0]]))):
        col, row = int(col), int(row)
        box = ink[row - 30 : row + 6, col - 20 : col + 20]
        rows, _ = np.nonzero(box)
        assert rows.max() + row - 30 <= row  # nothing below the point: the robot stays visible
        assert rows.max() - rows.min() >= 10  # glyphs at least 10 px tall
        patch = f[row - 30 : row, col - 20 : col + 20]
        assert (patch == 255).all(axis=2).any() and (patch == 0).all(axis=2).any()  # white, outlined


def test_labels_differ_per_number():
    project = overlay.top_view(10.0, 160, 120)
    frames = []
    for n in (1, 8):
        image, draw = canvas()
        points = np.zeros((n, 3))
        points[:-1, 0] = 100.0  # all but the last label land outside the picture
        overlay.draw_labels(draw, project, points)
        frames.append(np.asarray(image))
    assert not np.array_equal(frames[0], frames[1])  # "0" and "7" at the same place


def test_font_is_a_truetype_font():
    assert overlay.font(16).getbbox("0")[3] > 10
