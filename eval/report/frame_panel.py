"""A video frame that says what it shows: the title, the time, a legend and the floor's scale."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from ifc_bench.envs.render import floor_colors, pixel_of

__all__ = ["PANEL_WIDTH", "FramePanel"]

PANEL_WIDTH = 256
"""Width in pixels of the panel beside the scene (even, as H.264 needs)."""

_INK = (20, 20, 20)
_RING = (0, 0, 0)
_HALO = (255, 255, 255)


@lru_cache(maxsize=8)
def _font(size: int):
    """DejaVu Sans, the TrueType font matplotlib ships: the same glyphs on every machine."""
    import matplotlib  # here: matplotlib is slow to import; its data folder only

    path = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    return ImageFont.truetype(str(path), size)


def _ring(draw, xy, radius, width):
    """The demonstrator's mark: a black ring with a thin white halo, visible on any colour."""
    x, y = xy
    r = radius + width
    draw.ellipse((x - r - 1, y - r - 1, x + r + 1, y + r + 1), outline=_HALO, width=width + 2)
    draw.ellipse((x - r, y - r, x + r, y + r), outline=_RING, width=width)


class FramePanel:
    """Composes each rendered frame with a panel: title, time, legend, floor scale.

    Parameters
    ----------
    title : list of str
        The panel's heading, a line each.
    entries : list of (label, RGB in [0, 1])
        The legend: the demonstrator first (a ring, drawn over everything), then one disk per
        method in the order they are drawn (where masses overlap, the later one is on top).
    dt : float
        Seconds per frame, for the clock.
    n_frames : int
        Frames in the video, for the clock's total.
    height : int
        Frame height in pixels (the scene is square).
    mass_radius : float
        The masses' radius in state units, for the ring's size.
    """

    def __init__(self, title, entries, *, dt, n_frames, height, mass_radius=0.02,
                 cost="f(q)"):
        self.dt, self.n_frames, self.height = float(dt), int(n_frames), int(height)
        self._cost = cost
        scale = self.height / 480
        self._radius = max(3, round(mass_radius * self.height * 1.15))
        self._ring_width = max(2, round(2 * scale))
        self._text = _font(max(8, round(13 * scale)))
        self._bold = _font(max(9, round(15 * scale)))
        self._pad = max(4, round(10 * scale))
        panel = Image.new("RGB", (PANEL_WIDTH, self.height), (248, 248, 248))
        draw = ImageDraw.Draw(panel)
        y = self._pad
        for line in title:
            draw.text((self._pad, y), line, fill=_INK, font=self._bold)
            y += round(20 * scale)
        self._clock_y = y + round(4 * scale)
        y = self._clock_y + round(30 * scale)
        row = round(22 * scale)
        for k, (label, rgb) in enumerate(entries):
            centre = (self._pad + self._radius + 2, y + row // 2)
            if k == 0:
                _ring(draw, centre, self._radius - self._ring_width, self._ring_width)
            else:
                r = round(mass_radius * self.height)
                color = tuple(int(round(255 * c)) for c in rgb)
                draw.ellipse((centre[0] - r, centre[1] - r, centre[0] + r, centre[1] + r),
                             fill=color)
            draw.text((self._pad + 2 * self._radius + 10, y + row // 2), label, fill=_INK,
                      font=self._text, anchor="lm")
            y += row
        draw.text((self._pad, y + round(4 * scale)), "on top: the demonstrator, then lower rows",
                  fill=(90, 90, 90), font=_font(max(7, round(11 * scale))))
        self._draw_scale(draw, y + round(36 * scale), scale)
        self._panel = np.asarray(panel)

    def _draw_scale(self, draw, y, scale):
        """The floor's colour bar: the task's cost, blue low, red high, white zero."""
        draw.text((self._pad, y), f"floor: the task's cost {self._cost}", fill=_INK,
                  font=self._text)
        top, bar = y + round(20 * scale), round(14 * scale)
        left, right = self._pad, PANEL_WIDTH - self._pad
        colors = (floor_colors(right - left) * 255).round().astype(np.uint8)
        for i, color in enumerate(colors):
            draw.line((left + i, top, left + i, top + bar), fill=tuple(int(c) for c in color))
        draw.rectangle((left, top, right - 1, top + bar), outline=(120, 120, 120))
        below = top + bar + round(3 * scale)
        draw.text((left, below), "low", fill=_INK, font=self._text)
        draw.text(((left + right) // 2, below), "0", fill=_INK, font=self._text, anchor="ma")
        draw.text((right, below), "high", fill=_INK, font=self._text, anchor="ra")

    def compose(self, frame, step, demonstrator_q):
        """The frame (H, H, 3) with the demonstrator's ring at state q, beside the panel at
        time step ``step``: (H, H + PANEL_WIDTH, 3) uint8."""
        scene = Image.fromarray(frame)
        draw = ImageDraw.Draw(scene)
        x, y = pixel_of(demonstrator_q, frame.shape[1], frame.shape[0])
        _ring(draw, (x, y), self._radius, self._ring_width)
        panel = Image.fromarray(self._panel.copy())
        clock = (f"t = {step * self.dt:.2f} s of {(self.n_frames - 1) * self.dt:.2f} s   "
                 f"(step {step})")
        ImageDraw.Draw(panel).text((self._pad, self._clock_y), clock, fill=_INK,
                                   font=self._text)
        return np.concatenate([np.asarray(scene), np.asarray(panel)], axis=1)
