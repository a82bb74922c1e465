"""The report of a small simulated run in headless Chromium: every page loads without console errors,
every image resolves, and a trajectory page shows its steps (skipped when Chromium is absent)."""

from __future__ import annotations

import pytest

from openmobile_core.analysis.instructions import default_benchmark_path, read_instructions, run_instructions
from openmobile_core.analysis.overlap import overlap, write_overlap
from openmobile_core.memory.embed import make_embedder
from openmobile_core.report.site import write_report
from openmobile_core.store import Store
from tests.unit.analysis_helpers import analysis_run
from tests.unit.report_browser import CHROMIUM, Browser
from tests.unit.synthesis_helpers import RUN

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    data = analysis_run(tmp_path_factory.mktemp("base"), tmp_path_factory.mktemp("browser") / "d")
    analysis = data / "analysis"
    with Store(data) as store:
        result = overlap(
            run_instructions(store, RUN), read_instructions(default_benchmark_path()), make_embedder()
        )
        write_overlap(result, analysis)
        write_report(store, RUN, data / "site", analysis_dir=analysis, page_size=4)
    return data / "site"


@pytest.fixture(scope="module")
def browser():
    b = Browser()
    yield b
    b.close()


def test_every_page_loads_clean_with_its_images(site, browser, tmp_path) -> None:
    pages = sorted(site.glob("*.html"))
    assert len(pages) >= 10
    for page in pages:
        check = browser.check(
            page, screenshot=tmp_path / f"{page.stem}.png" if page.name == "index.html" else None
        )
        assert check.errors == [], f"{page.name}: {check.errors}"
        if not page.name.startswith("trajectories-"):  # the list pages are tables only
            assert check.images, f"{page.name} shows no image"
        broken = [src for src, ok in check.images if not ok]
        assert broken == [], f"{page.name}: images that do not resolve: {broken}"
    assert (tmp_path / "index.png").read_bytes()[:4] == b"\x89PNG"


def test_trajectory_page_shows_steps_in_the_browser(site, browser) -> None:
    page = sorted(site.glob("traj-*.html"))[0]
    check = browser.check(page)
    assert check.text.count("step ") >= 3 and "intervention" in check.text and "monitor:" in check.text
    assert sum(src.startswith("img/s320-") for src, ok in check.images if ok) == 3


def test_a_broken_image_is_caught(site, browser, tmp_path) -> None:
    # The check itself must fail on a missing image: a page pointing at one is reported.
    bad = site / "broken-check.html"
    bad.write_text(
        '<!doctype html><html><head><link rel="icon" href="data:,"></head><body><img src="img/nope.jpg"></body></html>'
    )
    try:
        check = browser.check(bad)
    finally:
        bad.unlink()
    assert check.images == [("img/nope.jpg", False)]
    assert any("ERR_FILE_NOT_FOUND" in e for e in check.errors)
