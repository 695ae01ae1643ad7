"""Write rendered frames to a video file: mp4 through imageio-ffmpeg, GIF as the fallback.

The file appears whole or not at all: frames go to a temporary file next to the target, which
then replaces it (``os.replace``), so a crash never leaves a half-written video under the
real name and a reader never sees a partial file.
"""

from __future__ import annotations

import logging
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from numpy.typing import NDArray

log = logging.getLogger(__name__)

VIDEO_SUFFIXES = (".mp4", ".gif")
"""File types :func:`write_video` can write."""


def _check_frame(frame: NDArray[np.uint8], shape: tuple[int, ...] | None, index: int) -> None:
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ValueError(
            f"frame {index} must be a uint8 H×W×3 array, got dtype {frame.dtype} shape {frame.shape}"
        )
    if shape is not None and frame.shape != shape:
        raise ValueError(
            f"frame {index} has shape {frame.shape} but the first frame has {shape}; all must match"
        )


def _write(path: Path, frames: list[NDArray[np.uint8]], fps: float) -> None:
    if path.suffix == ".mp4":
        # macro_block_size=1 keeps the exact frame size (320×240 etc.); yuv420p plays everywhere
        writer = imageio.get_writer(
            path, format="FFMPEG", fps=fps, codec="libx264", macro_block_size=1,
            pixelformat="yuv420p", ffmpeg_log_level="error",
        )  # fmt: skip
    else:
        writer = imageio.get_writer(path, format="GIF", duration=1000.0 / fps, loop=0)
    with writer:
        for frame in frames:
            writer.append_data(frame)


def write_video(
    path: str | os.PathLike[str], frames: Iterable[NDArray[np.uint8]], fps: float = 10.0
) -> Path:
    """Write ``frames`` to ``path`` (.mp4 or .gif), atomically.

    An mp4 that ffmpeg cannot write (no ffmpeg binary, codec missing) falls back to a GIF with
    the same stem, and the returned path says so.

    Args:
        path: target file; its folder must exist; the suffix picks the format.
        frames: uint8 H×W×3 images, all the same shape, at least one. Odd sizes are fine for GIF;
            mp4 (yuv420p) needs even width and height.
        fps: frames per second (> 0).

    Returns:
        The path actually written.

    Raises:
        ValueError: an unsupported suffix, a missing folder, no frames, bad frames or fps.
    """
    target = Path(path)
    if target.suffix.lower() not in VIDEO_SUFFIXES:
        raise ValueError(
            f"video path {str(target)!r} must end in one of {', '.join(VIDEO_SUFFIXES)}"
        )
    if not target.parent.is_dir():
        raise ValueError(
            f"cannot write video {str(target)!r}: folder {str(target.parent)!r} does not exist"
        )
    if target.is_dir():
        raise ValueError(f"cannot write video {str(target)!r}: it is a folder")
    if not (isinstance(fps, (int, float)) and np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    frames = [np.asarray(f) for f in frames]
    if not frames:
        raise ValueError("write_video needs at least one frame, got none")
    for i, frame in enumerate(frames):
        _check_frame(frame, frames[0].shape if i else None, i)
    target = target.with_suffix(target.suffix.lower())
    if target.suffix == ".mp4" and (frames[0].shape[0] % 2 or frames[0].shape[1] % 2):
        raise ValueError(
            f"mp4 needs even frame sizes, got {frames[0].shape[1]}×{frames[0].shape[0]}; use .gif or crop"
        )
    try:
        return _write_atomic(target, frames, fps)
    except (RuntimeError, OSError, ImportError) as exc:
        if target.suffix != ".mp4":
            raise
        fallback = target.with_suffix(".gif")
        log.warning("mp4 writing failed (%s); writing %s instead", exc, fallback)
        return _write_atomic(fallback, frames, fps)


def _write_atomic(target: Path, frames: list[NDArray[np.uint8]], fps: float) -> Path:
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        _write(tmp, frames, fps)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a video is meant to be shared
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target
