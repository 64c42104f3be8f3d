"""Writing frames to browser-playable MP4 (H.264) or GIF, streamed; reading back a video's size.

Frames go one at a time to ffmpeg, so a video of any length needs one frame of memory: MP4
through imageio's streaming writer (``imageio.v2.get_writer`` / ``append_data``); GIF through
``imageio_ffmpeg.write_frames``, the same ffmpeg pipe, because ``imageio.v2.get_writer`` on a
``.gif`` goes to the Pillow plugin, which keeps every frame until it closes (and the legacy
streaming GIF plugin writes unreadable files with Pillow >= 10.1). GIF frames get their own
256-colour palette each (ffmpeg palettegen/paletteuse, streamed).

The file is written under a temporary name beside the target and renamed into place only
when complete, so a failed or interrupted write never leaves a half-written video at ``path``.
"""

from __future__ import annotations

import math
import os
import pathlib
import tempfile
from collections.abc import Iterable

import imageio.v2 as imageio
import imageio_ffmpeg
import numpy as np

__all__ = ["write_video", "read_video_info"]

_SUFFIXES = (".mp4", ".gif")
_GIF_FILTER = "split[a][b];[a]palettegen=stats_mode=single[p];[b][p]paletteuse=new=1"


def _check_frame(frame, k, shape):
    """Frame k as an (H, W, 3) uint8 array of the first frame's shape, else ValueError."""
    frame = np.asarray(frame)
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ValueError(f"frames[{k}]: expected an RGB image (H, W, 3) of uint8, got "
                         f"{frame.dtype} {frame.shape}")
    if shape is not None and frame.shape != shape:
        raise ValueError(f"frames[{k}]: expected every frame to have the first frame's shape "
                         f"{shape}, got {frame.shape}")
    return frame


def _even(frame):
    """Crop a frame to even width and height (H.264 with yuv420p needs both even)."""
    h, w = frame.shape[:2]
    return frame[: h - h % 2, : w - w % 2]


def write_video(path, frames: Iterable[np.ndarray], fps: float) -> pathlib.Path:
    """Stream frames (H, W, 3) uint8 to ``path``: .mp4 (H.264, yuv420p, +faststart) or .gif.

    For MP4 an odd width or height is cropped by one pixel to make it even (H.264/yuv420p
    requires it). Returns the path written. Raises ValueError on an unknown suffix, an empty
    frame sequence, or frames of varying shape or wrong dtype; nothing is left at ``path``.
    """
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    if suffix not in _SUFFIXES:
        raise ValueError(f"path: expected a file name ending in {' or '.join(_SUFFIXES)}, "
                         f"got {str(path)!r}")
    fps = float(fps)
    if not math.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: expected a finite value > 0, got {fps}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        write = _write_mp4 if suffix == ".mp4" else _write_gif
        if write(tmp, iter(frames), fps) == 0:
            raise ValueError("frames: expected at least one frame, got none")
        os.chmod(tmp, 0o644)  # mkstemp makes it private
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def _write_mp4(tmp, frames, fps) -> int:
    """H.264 in MP4 with yuv420p and the index up front (+faststart); returns the frame count."""
    count, shape = 0, None
    writer = imageio.get_writer(tmp, format="FFMPEG", fps=fps, codec="libx264",
                                pixelformat="yuv420p", macro_block_size=1,
                                ffmpeg_params=["-movflags", "+faststart"],
                                ffmpeg_log_level="error")
    try:
        for frame in frames:
            frame = _check_frame(frame, count, shape)
            shape = frame.shape
            writer.append_data(_even(frame))
            count += 1
    finally:
        writer.close()  # explicitly: imageio's __exit__ skips close() on an exception
    return count


def _write_gif(tmp, frames, fps) -> int:
    """Looping GIF, one palette per frame; returns the frame count."""
    count, shape, pipe = 0, None, None
    try:
        for frame in frames:
            frame = _check_frame(frame, count, shape)
            if pipe is None:
                shape = frame.shape
                pipe = imageio_ffmpeg.write_frames(
                    tmp, (shape[1], shape[0]), fps=fps, codec="gif", pix_fmt_in="rgb24",
                    pix_fmt_out="pal8", macro_block_size=1, ffmpeg_log_level="error",
                    output_params=["-filter_complex", _GIF_FILTER, "-loop", "0"])
                pipe.send(None)
            pipe.send(np.ascontiguousarray(frame))
            count += 1
    finally:
        if pipe is not None:
            pipe.close()
    return count


def read_video_info(path) -> dict:
    """Frame count, size and codec of a video file: {"n_frames", "width", "height", "fps", "codec"}.

    MP4 frames are counted by ffmpeg decoding the stream, GIF frames by Pillow: exact counts.
    """
    path = pathlib.Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"path: no video file at {str(path)!r}")
    suffix = path.suffix.lower()
    if suffix not in _SUFFIXES:
        raise ValueError(f"path: expected {' or '.join(_SUFFIXES)}, got {str(path)!r}")
    if suffix == ".gif":
        from PIL import Image  # here: Pillow (imageio's dependency) is needed for GIFs only

        with Image.open(path) as image:
            width, height = image.size
            duration = image.info.get("duration")
            return {"n_frames": int(image.n_frames), "width": width, "height": height,
                    "fps": 1000.0 / duration if duration else None, "codec": "gif"}
    reader = imageio_ffmpeg.read_frames(str(path))
    try:
        meta = next(reader)
    finally:
        reader.close()
    n_frames, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    width, height = meta["size"]
    return {"n_frames": int(n_frames), "width": int(width), "height": int(height),
            "fps": meta.get("fps"), "codec": meta.get("codec")}
