"""Write rendered frames to a video file as they come: mp4 through imageio-ffmpeg, GIF as the fallback.

Frames are streamed to the encoder one by one (an episode's frames never sit in memory all at
once), and the file appears whole or not at all: they go to a temporary file next to the target,
which then replaces it (``os.replace``), so a crash never leaves a half-written video under the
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


def _open_writer(path: Path, fps: float):
    if path.suffix == ".mp4":
        # macro_block_size=1 keeps the exact frame size (320×240 etc.); yuv420p plays everywhere
        return imageio.get_writer(
            path, format="FFMPEG", fps=fps, codec="libx264", macro_block_size=1,
            pixelformat="yuv420p", ffmpeg_log_level="error",
        )  # fmt: skip
    return imageio.get_writer(path, format="GIF", duration=1000.0 / fps, loop=0)


def check_video_path(path: str | os.PathLike[str]) -> Path:
    """``path`` with its suffix lower-cased, if a video can be written there.

    Raises:
        ValueError: an unsupported suffix, a missing folder, or a folder in its place.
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
    return target.with_suffix(target.suffix.lower())


class VideoWriter:
    """A video written frame by frame while the episode runs, so no frame waits in memory.

    Frames are encoded into a temporary file next to the target as they come; :meth:`close`
    renames it onto the target, :meth:`abort` removes it, and leaving a ``with`` block by an
    exception aborts, so a failed episode leaves no file. An mp4 that ffmpeg cannot start (no
    binary, codec missing) becomes a GIF with the same stem at the first frame, and
    :attr:`path` says so. (A GIF is assembled by Pillow when closed, so it does hold its frames.)

    Args:
        path: target file (.mp4 or .gif); its folder must exist.
        fps: frames per second (> 0).

    Raises:
        ValueError: as :func:`check_video_path`, or a bad fps.
    """

    def __init__(self, path: str | os.PathLike[str], fps: float = 10.0) -> None:
        self.path = check_video_path(path)
        if not (isinstance(fps, (int, float)) and np.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be a positive number, got {fps!r}")
        self.fps = float(fps)
        self.frames = 0
        """Frames appended so far."""
        self._shape: tuple[int, ...] | None = None
        self._tmp: Path | None = None
        self._writer = None

    def _start(self, frame: NDArray[np.uint8]) -> None:
        """Open the temporary file and encode the first frame; fall back to GIF if mp4 fails."""
        if self.path.suffix == ".mp4" and (frame.shape[0] % 2 or frame.shape[1] % 2):
            raise ValueError(
                f"mp4 needs even frame sizes, got {frame.shape[1]}×{frame.shape[0]}; use .gif or crop"
            )
        try:
            self._open_and_write(frame)
        except (RuntimeError, OSError, ImportError) as exc:
            self.abort()
            if self.path.suffix != ".mp4":
                raise
            fallback = self.path.with_suffix(".gif")
            log.warning("mp4 writing failed (%s); writing %s instead", exc, fallback)
            self.path = fallback
            self._open_and_write(frame)

    def _open_and_write(self, frame: NDArray[np.uint8]) -> None:
        fd, name = tempfile.mkstemp(
            prefix=f".{self.path.stem}.", suffix=self.path.suffix, dir=self.path.parent
        )
        os.close(fd)
        self._tmp = Path(name)
        self._writer = _open_writer(self._tmp, self.fps)
        self._writer.append_data(frame)

    def append(self, frame: NDArray[np.uint8]) -> None:
        """Encode one more frame (uint8 H×W×3, the first frame's shape).

        Raises:
            ValueError: a bad frame, or an odd size for mp4.
        """
        frame = np.asarray(frame)
        _check_frame(frame, self._shape, self.frames)
        if self._writer is None:
            self._start(frame)
            self._shape = frame.shape
        else:
            self._writer.append_data(frame)
        self.frames += 1

    def close(self) -> Path:
        """Finish the file and move it onto :attr:`path`; returns that path.

        Raises:
            ValueError: no frame was appended (nothing is written).
        """
        if self._writer is None:
            self.abort()
            raise ValueError(f"a video needs at least one frame, got none; {self.path} not written")
        try:
            self._writer.close()
            self._writer = None
            os.chmod(self._tmp, 0o644)  # mkstemp makes it private; a video is meant to be shared
            os.replace(self._tmp, self.path)
        finally:
            self.abort()
        return self.path

    def abort(self) -> None:
        """Stop and remove the temporary file; the target is left as it was."""
        writer, self._writer = self._writer, None
        if writer is not None:
            try:
                writer.close()
            except Exception:  # noqa: BLE001 - the file is being thrown away; its error is moot
                log.debug("closing an aborted video writer failed", exc_info=True)
        if self._tmp is not None:
            self._tmp.unlink(missing_ok=True)
            self._tmp = None

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def write_video(
    path: str | os.PathLike[str], frames: Iterable[NDArray[np.uint8]], fps: float = 10.0
) -> Path:
    """Write ``frames`` to ``path`` (.mp4 or .gif) through a :class:`VideoWriter`, atomically.

    Args:
        path: target file; its folder must exist; the suffix picks the format.
        frames: uint8 H×W×3 images, all the same shape, at least one (an iterator is consumed
            one frame at a time). Odd sizes are fine for GIF; mp4 (yuv420p) needs even ones.
        fps: frames per second (> 0).

    Returns:
        The path actually written (a GIF where mp4 could not be written).

    Raises:
        ValueError: an unsupported suffix, a missing folder, no frames, bad frames or fps.
    """
    with VideoWriter(path, fps) as writer:
        for frame in frames:
            writer.append(frame)
    return writer.path
