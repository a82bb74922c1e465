"""The HTML report of a small simulated run: every page present, links and images relative and
resolving, a trajectory page with its steps, pagination, and an existing non-report directory refused."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import pytest
from typer.testing import CliRunner

from openmobile_core.errors import ConfigError
from openmobile_core.report.site import write_report
from openmobile_core.store import Store
from tests.unit.analysis_helpers import analysis_run
from tests.unit.synthesis_helpers import CONTACTS, RUN


class _Refs(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.images: list[str] = []
        self.scripts = 0

    def handle_starttag(self, tag, attrs) -> None:
        a = dict(attrs)
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        if tag == "img":
            self.images.append(a.get("src") or "")
        if tag in ("script", "iframe"):
            self.scripts += 1


def refs(page: Path) -> _Refs:
    parser = _Refs()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    data = analysis_run(tmp_path_factory.mktemp("base"), tmp_path_factory.mktemp("report") / "d")
    out = data / "site"
    with Store(data) as store:
        summary = write_report(store, RUN, out, page_size=4)
    return out, summary


def test_every_link_and_image_is_relative_and_resolves(site) -> None:
    out, summary = site
    pages = sorted(out.glob("*.html"))
    assert summary.pages == len(pages) and summary.missing_images == 0
    names = {p.name for p in pages}
    assert {"index.html", "trajectories-1.html", "trajectories-2.html", f"app-{CONTACTS}.html"} <= names
    assert len([n for n in names if n.startswith("traj-")]) == summary.trajectories == 6
    for page in pages:
        r = refs(page)
        assert r.scripts == 0
        for ref in r.links + r.images:
            assert not re.match(r"^(/|[a-z]+:)", ref), f"{page.name}: {ref} is not relative"
            target = out / ref.split("#")[0]
            assert target.is_file(), f"{page.name}: {ref} does not resolve"
        assert str(out) not in page.read_text() and "/tmp/" not in page.read_text()


def test_app_page_has_gallery_graph_and_tasks(site) -> None:
    out, _ = site
    html = (out / f"app-{CONTACTS}.html").read_text()
    r = refs(out / f"app-{CONTACTS}.html")
    assert any(src.startswith("img/graph-") for src in r.images)
    assert sum(src.startswith("img/t216-") for src in r.images) >= 3  # screen thumbnails
    assert "Ann Lee" in html and "low_clarity" in html  # accepted and filtered tasks, with the reason
    assert "member" in html


def test_trajectory_page_shows_its_steps(site) -> None:
    out, _ = site
    page = sorted(out.glob("traj-*.html"))[0]
    html = page.read_text()
    assert html.count('class="step') == 3
    assert "intervention" in html and "deviated" in html and "the learner opened the wrong screen" in html
    assert "learner" in html and "expert" in html and "mobile_use" in html
    steps = [src for src in refs(page).images if src.startswith("img/s320-")]
    assert len(steps) == 3


def test_marker_is_drawn_at_the_tap(site) -> None:
    from PIL import Image

    from openmobile_core.report.images import MARKER, mark
    from openmobile_core.ui.actions import Action

    image = mark(Image.new("RGB", (100, 200), "white"), Action.click(500, 500))
    assert image.getpixel((50, 100)) == MARKER  # the centre dot of the ring
    assert image.getpixel((5, 5)) == (255, 255, 255)


def test_existing_non_report_directory_is_refused(tmp_path, site) -> None:
    out, _ = site
    keep = tmp_path / "mine"
    keep.mkdir()
    (keep / "notes.txt").write_text("mine")
    with Store(out.parent) as store, pytest.raises(ConfigError, match="not an earlier report"):
        write_report(store, RUN, keep)
    assert (keep / "notes.txt").read_text() == "mine"


def test_report_cli_replaces_an_earlier_report(site, tmp_path) -> None:
    from openmobile_cli.main import app

    out, _ = site
    target = tmp_path / "r"
    for _ in range(2):
        res = CliRunner().invoke(
            app, ["--data-dir", str(out.parent), "report", "--run", RUN, "--out", str(target)]
        )
        assert res.exit_code == 0, res.output
    assert (target / "index.html").is_file() and "report of run" in res.output


def test_a_failed_build_leaves_nothing(tmp_path) -> None:
    with Store(tmp_path / "d") as store, pytest.raises(ConfigError, match="no run"):
        write_report(store, "nope", tmp_path / "r")
    assert not (tmp_path / "r").exists() and not (tmp_path / ".r.building").exists()
