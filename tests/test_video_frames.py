"""What a video frame shows: coinciding masses without a mixed colour, the ring, the clock."""

import numpy as np

from ifc_bench.envs.overlay import render_overlay
from ifc_bench.envs.render import pixel_of
from ifc_bench.eval.report.frame_panel import PANEL_WIDTH, FramePanel

SIZE = 160
RED, BLUE = (0.9, 0.1, 0.1), (0.1, 0.2, 0.9)


def test_coinciding_masses_show_the_later_ones_colour_not_a_mix(gl):
    path = np.tile([0.5, 0.5], (3, 1))
    near = path + [3e-5, -2e-5]   # imitators that follow closely: nearly the same sphere
    frame = list(render_overlay([path, near], [RED, BLUE], width=SIZE, height=SIZE))[-1]
    col, row = pixel_of([0.5, 0.5], SIZE, SIZE).astype(int)
    disk = frame[row - 3:row + 4, col - 3:col + 4].reshape(-1, 3).astype(int)
    blue, red = disk[:, 2] > disk[:, 0] + 40, disk[:, 0] > disk[:, 2] + 40
    assert not red.any() and blue.sum() > 20, disk   # only the later mass (and the floor)


def test_the_panel_rings_the_demonstrator_and_the_clock_runs():
    panel = FramePanel(["Example task 1", "from a new start"],
                       [("demonstrator", (0, 0, 0)), ("flat imitator", (0.2, 0.6, 0.2))],
                       dt=0.02, n_frames=11, height=SIZE)
    scene = np.full((SIZE, SIZE, 3), 255, np.uint8)
    first = panel.compose(scene, 0, [0.25, 0.75])
    last = panel.compose(scene, 10, [0.25, 0.75])
    assert first.shape == (SIZE, SIZE + PANEL_WIDTH, 3) and first.dtype == np.uint8
    col, row = pixel_of([0.25, 0.75], SIZE, SIZE)
    ys, xs = np.nonzero(first[:, :SIZE].max(axis=2) < 60)           # the ring's black pixels
    distance = np.hypot(xs - col, ys - row)
    assert len(ys) > 20 and distance.min() > 2 and distance.max() < 12  # a ring, not a disk
    assert np.all(first[int(row), int(col)] == 255)                    # hollow: the mass shows
    changed = np.nonzero(np.any(first != last, axis=2))
    assert changed[1].min() >= SIZE                                  # only the panel's clock
    assert np.array_equal(panel.compose(scene, 10, [0.25, 0.75]), last)
