"""What a person opens: the figures, the videos and report.html (in headless Chromium)."""

import html.parser
import json
import shutil
import subprocess

import imageio.v2 as imageio
import numpy as np
import pytest

from ifc_bench.eval.report import FIGURES
from ifc_bench.eval.report.frame_panel import PANEL_WIDTH

CHROMIUM = next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome"))
                 if p), None)


class _Refs(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs = []

    def handle_starttag(self, tag, attrs):
        self.refs += [(tag, value) for name, value in attrs if name in ("src", "href", "poster")]


def _refs(page):
    parser = _Refs()
    parser.feed(page)
    return parser.refs


def test_figures_exist_and_are_not_blank(quick_results):
    for name in FIGURES:
        image = imageio.imread(quick_results / name)
        assert image.shape[0] > 300 and image.shape[1] > 300, name
        rgb = image[..., :3].reshape(-1, 3)
        assert len(np.unique(rgb, axis=0)) > 200, f"{name} looks blank"
        # Data, not just axes and text: every figure draws in colour (maps, trails, boxes).
        saturated = (rgb.max(axis=1).astype(int) - rgb.min(axis=1)) > 60
        assert saturated.mean() > 0.02, f"{name} has no coloured data drawn"


def test_videos_have_the_frames_and_size(quick_results):
    results = json.loads((quick_results / "results.json").read_text())
    frames = results["config"]["n_steps"] + 1
    mp4s = sorted(quick_results.glob("*.mp4"))
    assert 1 <= len(mp4s) <= 8
    for mp4 in mp4s:
        reader = imageio.get_reader(mp4)
        count = sum(1 for _ in reader)
        meta = reader.get_meta_data()
        reader.close()
        assert count == frames, mp4.name
        assert tuple(meta["size"]) == (480 + PANEL_WIDTH, 480)   # the scene, then the panel
        poster = imageio.imread(mp4.with_suffix(".png"))
        assert poster.shape == (480, 480 + PANEL_WIDTH, 3), mp4.name
    assert not list(quick_results.glob("*.gif"))   # posters, not GIF previews


def test_report_references_only_existing_files(quick_results):
    page = (quick_results / "report.html").read_text()
    refs = _refs(page)
    kinds = {tag for tag, _ in refs}
    assert {"img", "video"} <= kinds
    for _, ref in refs:
        assert not ref.startswith(("/", "http:", "https:")), ref
        assert (quick_results / ref).is_file(), ref
    for name in FIGURES:
        assert name in page
    markdown = (quick_results / "report.md").read_text()
    for name in FIGURES:
        assert f"({name})" in markdown


_CHECK = """
<script>
window.addEventListener("load", async () => {
  const images = [...document.images].map(i => ({src: i.getAttribute("src"),
                                                 ok: i.complete && i.naturalWidth > 0}));
  const videos = await Promise.all([...document.querySelectorAll("video")].map(v =>
      new Promise(done => {
        const report = () => done({src: v.getAttribute("src"), duration: v.duration});
        if (v.readyState >= 1) report();
        v.addEventListener("loadedmetadata", report);
        v.addEventListener("error", () => done({src: v.getAttribute("src"), duration: -1}));
        v.load();
      })));
  const out = document.createElement("pre");
  out.id = "check";
  out.textContent = JSON.stringify({images, videos});
  document.body.appendChild(out);
});
</script>
"""


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (apt-get install "
                    "chromium); report.html is still checked structurally above")
def test_report_opens_in_headless_chromium(quick_results, tmp_path):
    page = (quick_results / "report.html").read_text()
    check = quick_results / "check_report.html"
    check.write_text(page.replace("</body>", _CHECK + "</body>"))
    try:
        dom = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--autoplay-policy=no-user-gesture-required", f"--user-data-dir={tmp_path}",
             "--virtual-time-budget=20000", "--dump-dom", check.as_uri()],
            capture_output=True, text=True, timeout=180).stdout
    finally:
        check.unlink()
    start = dom.find('<pre id="check">')
    assert start >= 0, "the page's check script did not run"
    result = json.loads(html.unescape(dom[start + len('<pre id="check">'):dom.find("</pre>", start)]))
    assert len(result["images"]) == len(FIGURES)
    assert all(image["ok"] for image in result["images"]), result["images"]
    assert result["videos"], "no video elements"
    n_frames = json.loads((quick_results / "results.json").read_text())["config"]["n_steps"] + 1
    for video in result["videos"]:
        assert video["duration"] == pytest.approx(n_frames / 50, rel=0.1), video


def test_pictures_drawn_in_two_processes_are_the_same_bytes(quick_results, tmp_path):
    """Half the pictures drawn in a process beside this one: the same files, byte for byte,
    as one process draws, listed in the same order."""
    from ifc_bench.eval.report import make_pictures

    drawn = {}
    for processes in (1, 2):
        out = tmp_path / f"in{processes}"
        shutil.copytree(quick_results, out)
        for path in [*out.glob("fig*.png"), *out.glob("task*")]:
            path.unlink()
        figures, videos = make_pictures(out, max_videos=3, processes=processes)
        assert sorted(p.name for p in out.glob("fig*.png")) == sorted(p.name for p in figures)
        drawn[processes] = [(p.name, p.read_bytes()) for p in figures + videos]
    assert [name for name, _ in drawn[1]] == [
        "fig1_dictionaries.png", "fig2_reproductions.png", "fig3_imitators.png",
        "fig4_errors.png", "task0_same_start.mp4", "task0_same_start.png",
        "task1_same_start.mp4", "task1_same_start.png", "task2_same_start.mp4",
        "task2_same_start.png"]
    assert drawn[2] == drawn[1]


def test_same_results_give_byte_identical_videos_and_posters(quick_results, tmp_path):
    """Rendered again, in this process (after other work, on reused memory), the first
    video and its poster come out byte for byte as ``reproduce`` wrote them."""
    from ifc_bench.eval.report import make_videos

    made = make_videos(quick_results, tmp_path, max_videos=1)
    assert [p.name for p in made] == ["task0_same_start.mp4", "task0_same_start.png"]
    for path in made:
        assert path.read_bytes() == (quick_results / path.name).read_bytes(), path.name
