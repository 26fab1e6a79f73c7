"""The HTML report renders in headless Chromium: its DOM has the summary table and a section per
case with the four previews side by side, every <img> points at a PNG that exists, and the
screenshot shows the images (not a blank page).

The report comes from `burnish conform check` on copies of four stored references, one of them
perturbed so that a FAIL row exists. Chromium is Debian's `chromium`, installed by
`scripts/dev.sh setup`; the test fails (never skips) without it.
"""

import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest

from burnish.cli import main
from burnish.conformance.reference.output import read_exr, write_exr
from burnish.conformance.runner.cases import load_cases
from burnish.conformance.runner.references import reference_paths

PATTERN = "hard-[dils]*-punctual"             # four small punctual cases, sorted by id
PERTURBED = "hard-delta-near-clamp-punctual"  # the first section, so it lies inside the screenshot
PANELS = ["reference", "candidate", "FLIP", "fail mask"]
CHROMIUM_SECONDS = 60
WINDOW = (1280, 2000)
# Flags for a root user in a container with no network: no sandbox (root), no GPU, and none of
# the background connections a closed network refuses.
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
FAIL_RED = np.array([255, 32, 32])            # report.fail_overlay's colour of a failing pixel
VOID = {"br", "img", "link", "meta"}           # elements with no end tag


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The report folder of `conform check` on the four copies, the perturbed one failing."""
    folder = tmp_path_factory.mktemp("renders")
    cases = load_cases(PATTERN, twins=False)
    assert PERTURBED in [c.id for c in cases]
    for case in cases:
        shutil.copy(reference_paths(case.id)["radiance"], folder / f"{case.id}.exr")
    path = folder / f"{PERTURBED}.exr"
    image = read_exr(path)[..., :3]
    image[20:60, 40:100] += 0.2                # a bright rectangle: every pixel of it fails
    write_exr(path, image)
    assert main(["conform", "check", str(folder), "--cases", PATTERN, "--report", str(folder / "report")]) == 1
    return folder / "report", [c.id for c in cases]


def _chromium(tmp_path, *args):
    """Run headless Chromium with a fresh profile; returns its stdout."""
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("chromium is not installed: run scripts/dev.sh setup (it installs Debian's chromium)")
    profile = tmp_path / f"profile-{len(list(tmp_path.glob('profile-*')))}"
    profile.mkdir()
    try:
        run = subprocess.run([chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args],
                             capture_output=True, text=True, timeout=CHROMIUM_SECONDS)
    except subprocess.TimeoutExpired:
        pytest.fail(f"chromium {' '.join(args)}: no answer within {CHROMIUM_SECONDS} s")
    assert run.returncode == 0, f"chromium {' '.join(args)} exited {run.returncode}:\n{run.stderr[-2000:]}"
    return run.stdout


class _Page(HTMLParser):
    """The parts of the report the test checks: summary rows, sections, images and captions."""

    def __init__(self):
        super().__init__()
        self.rows, self.sections, self.title = [], {}, ""
        self._stack, self._row, self._section = [], None, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag not in VOID:
            self._stack.append(tag)
        if tag == "tr" and self._section is None:
            self._row = {"class": attrs.get("class", ""), "cells": [], "href": None}
            self.rows.append(self._row)
        elif tag == "a" and self._row is not None:
            self._row["href"] = attrs.get("href")
        elif tag == "section":
            self._section = {"class": attrs.get("class", "").split(), "h2": "", "imgs": [], "captions": []}
            self.sections[attrs.get("id")] = self._section
        elif tag == "img" and self._section is not None:
            self._section["imgs"].append(attrs.get("src"))
        elif tag in ("td", "th") and self._row is not None and self._section is None:
            self._row["cells"].append("")

    def handle_endtag(self, tag):
        while self._stack and self._stack.pop() != tag:
            pass
        if tag == "tr":
            self._row = None
        elif tag == "section":
            self._section = None

    def handle_data(self, data):
        where = self._stack[-1] if self._stack else None
        if where == "title":
            self.title += data
        elif self._section is not None and where == "h2":
            self._section["h2"] += data
        elif self._section is not None and where == "figcaption":
            self._section["captions"].append(data)
        elif self._row is not None and self._row["cells"] and self._section is None:
            self._row["cells"][-1] += data


def test_report_dom_in_chromium_has_summary_and_every_case(report, tmp_path):
    folder, ids = report
    page = _Page()
    page.feed(_chromium(tmp_path, "--dump-dom", (folder / "index.html").as_uri()))
    assert page.title == f"burnish conformance: {len(ids) - 1}/{len(ids)} pass"

    header, *rows = page.rows
    assert header["cells"][0] == "case" and header["cells"][-1] == "result"
    assert [r["cells"][0] for r in rows] == ids, "the summary table has one row per case, in order"
    for row in rows:
        want = "FAIL" if row["cells"][0] == PERTURBED else "pass"
        assert (row["cells"][-1], row["class"], row["href"]) == (want, want.lower(), f"#{row['cells'][0]}")

    assert list(page.sections) == ids, "one section per case, in the summary's order"
    for cid, section in page.sections.items():
        want = "FAIL" if cid == PERTURBED else "pass"
        assert section["h2"] == f"{cid}: {want}" and want.lower() in section["class"]
        assert section["captions"] == PANELS, f"{cid}: reference, candidate, FLIP, fail mask side by side"
        assert len(section["imgs"]) == len(PANELS)
        for src in section["imgs"]:
            path = folder / src
            assert path.is_file(), f"{cid}: <img src='{src}'> is missing"
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{src} is not a PNG"


def test_report_screenshot_in_chromium_shows_the_images(report, tmp_path):
    folder, _ = report
    shot = tmp_path / "report.png"
    _chromium(tmp_path, f"--screenshot={shot}", f"--window-size={WINDOW[0]},{WINDOW[1]}", "--hide-scrollbars",
              (folder / "index.html").as_uri())
    import OpenImageIO as oiio

    pixels = oiio.ImageBuf(str(shot)).get_pixels(oiio.UINT8)[..., :3].astype(np.int64)
    assert pixels.shape[:2] == (WINDOW[1], WINDOW[0])
    assert pixels.std() > 20.0, "the screenshot is blank"
    # The page is light (#fafafa) with text; the renders' black backgrounds only come from decoded images.
    dark = np.all(pixels < 16, axis=-1).mean()
    assert dark > 0.05, f"only {100 * dark:.1f} % of the screenshot is dark: the images did not draw"
    # The perturbed case's fail mask: its failing rectangle in the overlay's red.
    red = np.all(np.abs(pixels - FAIL_RED) <= 8, axis=-1).sum()
    assert red > 1000, f"{red} fail-mask red pixels in the screenshot: the fail mask of {PERTURBED} did not draw"
