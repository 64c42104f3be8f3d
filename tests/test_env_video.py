"""Video files: browser-playable MP4 and GIF, streamed, written atomically, read back."""

import subprocess
import tracemalloc

import imageio_ffmpeg
import numpy as np
import pytest

from ifc_bench.envs.overlay import render_overlay
from ifc_bench.envs.video import read_video_info, write_video


def frames(n, height=48, width=64):
    """A moving bar, so no two frames are alike."""
    for i in range(n):
        frame = np.zeros((height, width, 3), np.uint8)
        frame[:, (i * 3) % width, :] = 255
        frame[..., 1] = i % 256
        yield frame


def stream_info(path):
    """ffmpeg's own description of the video stream (codec, pixel format)."""
    done = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)],
                          capture_output=True, text=True)
    return next(line for line in done.stderr.splitlines() if "Video:" in line)


def test_mp4_is_h264_yuv420p_faststart_with_every_frame(tmp_path):
    path = write_video(tmp_path / "out.mp4", frames(37), fps=50)
    info = read_video_info(path)
    assert info["n_frames"] == 37 and (info["width"], info["height"]) == (64, 48)
    assert info["fps"] == pytest.approx(50) and info["codec"] == "h264"
    stream = stream_info(path)
    assert "h264" in stream and "yuv420p" in stream
    data = path.read_bytes()
    assert 0 <= data.find(b"moov") < data.find(b"mdat")  # index first: plays while loading


def test_mp4_crops_odd_sizes_to_even(tmp_path):
    path = write_video(tmp_path / "odd.mp4", frames(5, height=49, width=65), fps=25)
    info = read_video_info(path)
    assert (info["width"], info["height"], info["n_frames"]) == (64, 48, 5)


def test_gif_loops_with_every_frame_at_full_size(tmp_path):
    path = write_video(tmp_path / "out.gif", frames(23, height=49, width=65), fps=20)
    info = read_video_info(path)
    assert info == {"n_frames": 23, "width": 65, "height": 49, "fps": pytest.approx(20),
                    "codec": "gif"}
    from PIL import Image

    with Image.open(path) as image:
        assert image.info["loop"] == 0
        image.seek(10)
        column = np.asarray(image.convert("RGB"))[:, 30]
    assert column[:, 0].min() > 200  # the bar of frame 10 is at x = 30


def test_identical_frames_are_all_kept(tmp_path):
    still = (np.full((32, 32, 3), 128, np.uint8) for _ in range(12))
    assert read_video_info(write_video(tmp_path / "still.gif", still, fps=10))["n_frames"] == 12
    still = (np.full((32, 32, 3), 128, np.uint8) for _ in range(12))
    assert read_video_info(write_video(tmp_path / "still.mp4", still, fps=10))["n_frames"] == 12


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_frames_are_streamed_not_held(tmp_path, suffix):
    """120 frames of 256x256 (23 MB) go through with a few MB of Python memory."""
    tracemalloc.start()
    try:
        write_video(tmp_path / f"long{suffix}", frames(120, 256, 256), fps=50)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 4 * 256 * 256 * 3
    assert read_video_info(tmp_path / f"long{suffix}")["n_frames"] == 120


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, suffix):
    path = write_video(tmp_path / f"keep{suffix}", frames(4), fps=10)
    before = path.read_bytes()

    def broken():
        yield from frames(3)
        yield np.zeros((48, 64, 3), np.float32)

    with pytest.raises(ValueError, match=r"frames\[3\]: expected an RGB image"):
        write_video(path, broken(), fps=10)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]


@pytest.mark.parametrize("call, message", [
    (lambda d: write_video(d / "x.avi", frames(2), 10), "ending in .mp4 or .gif"),
    (lambda d: write_video(d / "x.mp4", iter(()), 10), "at least one frame"),
    (lambda d: write_video(d / "x.gif", frames(2), 0), "fps: expected a finite value > 0"),
    (lambda d: write_video(d / "x.mp4", [np.zeros((8, 8, 3), np.uint8),
                                         np.zeros((8, 10, 3), np.uint8)], 10),
     r"frames\[1\]: expected every frame to have the first frame's shape"),
    (lambda d: write_video(d / "x.gif", [np.zeros((8, 8), np.uint8)], 10),
     "expected an RGB image"),
])
def test_bad_video_inputs_raise_clear_errors(tmp_path, call, message):
    with pytest.raises(ValueError, match=message):
        call(tmp_path)
    assert not list(tmp_path.iterdir())


def test_read_video_info_rejects_missing_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="no video file"):
        read_video_info(tmp_path / "none.mp4")


def test_overlay_to_mp4_end_to_end(gl, tmp_path):
    t = np.linspace(0, 1, 30)[:, None]
    paths = [np.hstack([t, t]), np.hstack([t, 1 - t])]
    path = write_video(tmp_path / "overlay.mp4",
                       render_overlay(paths, beta=np.ones(25), width=96, height=96), fps=50)
    assert read_video_info(path)["n_frames"] == 30
