"""``openmobile sim``: apps table, catalog JSON, a launch-screen screenshot and the full gallery."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from PIL import Image
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.sim.app import ScreenDef
from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.catalog import catalog
from openmobile_core.sim.phone import Phone

SMS = "com.simplemobiletools.smsmessenger"
runner = CliRunner()


def _invoke(*args: str, tmp_path: Path):
    # --data-dir keeps any store the root might open inside the test's directory.
    return runner.invoke(app, ["--data-dir", str(tmp_path / "data"), *args])


def test_apps_lists_every_app_with_counts(tmp_path):
    result = _invoke("sim", "apps", tmp_path=tmp_path)
    assert result.exit_code == 0, result.output
    for a in catalog()["apps"]:
        assert a["package"] in result.output
        assert a["label"] in result.output
    assert "functionalities" in result.output and "total" in result.output
    rows = json.loads(_invoke("sim", "apps", "--json", tmp_path=tmp_path).output)
    by_pkg = {r["package"]: r for r in rows}
    for a in catalog()["apps"]:
        assert by_pkg[a["package"]]["templates"] == len(a["templates"])
        assert by_pkg[a["package"]]["functionalities"] == sum(
            len(t["functionalities"]) for t in a["templates"]
        )


def test_catalog_json_parses_and_meets_the_acceptance_counts(tmp_path):
    result = _invoke("sim", "catalog", "--json", tmp_path=tmp_path)
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data == json.loads(json.dumps(catalog()))
    templates = [t for a in data["apps"] for t in a["templates"]]
    funcs = [f for t in templates for f in t["functionalities"]]
    assert len({t["id"] for t in templates}) == len(templates)
    assert len({f["id"] for f in funcs}) == len(funcs)
    assert all(f["description"] for f in funcs)
    sms = next(a for a in data["apps"] if a["package"] == SMS)
    assert len(sms["templates"]) >= 8
    summary = _invoke("sim", "catalog", tmp_path=tmp_path)
    assert summary.exit_code == 0
    assert f"{len(templates)} templates, {len(funcs)} functionalities" in summary.output


def test_screenshot_is_the_launch_screen_as_a_1080x2400_png(tmp_path):
    out = tmp_path / "shots" / "sms.png"
    result = _invoke("sim", "screenshot", "--app", SMS, "--out", str(out), "--seed", "3", tmp_path=tmp_path)
    assert result.exit_code == 0, result.output
    assert "sms.main" in result.output
    img = Image.open(io.BytesIO(out.read_bytes()))
    assert img.format == "PNG" and img.size == (1080, 2400) and img.mode == "RGB"
    phone = Phone(seed=3)
    phone.launch(SMS)
    assert out.read_bytes() == phone.screenshot()  # the global --seed reached the phone
    other = tmp_path / "seed4.png"
    by_key = _invoke(
        "sim", "screenshot", "--app", "sms", "--out", str(other), "--seed", "4", tmp_path=tmp_path
    )
    assert by_key.exit_code == 0 and other.read_bytes() != out.read_bytes()


def test_screenshot_of_an_unknown_app_fails_clearly(tmp_path):
    result = _invoke(
        "sim", "screenshot", "--app", "com.nope", "--out", str(tmp_path / "x.png"), tmp_path=tmp_path
    )
    assert result.exit_code == 2
    assert "no simulated app" in result.output and not (tmp_path / "x.png").exists()


@pytest.fixture(scope="module")
def gallery_run(tmp_path_factory):
    """One gallery run with a deliberately broken template added to the SMS app."""
    sms = next(a for a in all_apps() if a.package == SMS)

    def broken(c) -> None:
        raise RuntimeError("this template is broken on purpose")

    sms.screens["broken"] = ScreenDef(
        app="sms",
        id="broken",
        title="Broken",
        kind="detail",
        activity=".Broken",
        overlay=False,
        build=broken,
        state_key=None,
        functionalities=(),
    )
    out = tmp_path_factory.mktemp("gallery")
    try:
        result = runner.invoke(
            app, ["--data-dir", str(out / "data"), "sim", "gallery", "--out", str(out / "g")]
        )
        strict = runner.invoke(
            app,
            [
                "--data-dir",
                str(out / "data"),
                "sim",
                "gallery",
                "--out",
                str(out / "s"),
                "--app",
                "sms",
                "--strict",
            ],
        )
    finally:
        del sms.screens["broken"]
    return result, strict, out / "g"


def test_gallery_writes_one_png_per_rendered_template_and_reports_failures(gallery_run):
    result, strict, out = gallery_run
    assert result.exit_code == 0, result.output
    assert "sms.broken" in result.output and "broken on purpose" in result.output
    assert strict.exit_code == 1 and "sms.broken" in strict.output
    only_sms = {p.name for p in (out.parent / "s").glob("*.png")}
    assert only_sms and all(name.startswith("sms.") for name in only_sms)
    expected = {t["id"] for a in catalog()["apps"] for t in a["templates"]}
    pngs = {p.name.removesuffix(".png") for p in out.glob("*.png")}
    assert "sms.broken" not in pngs
    assert pngs == expected  # every real template renders
    assert f"{len(pngs)} templates rendered, 1 failed" in result.output
    for p in out.glob("*.png"):
        with Image.open(p) as img:
            assert img.size == (1080, 2400)
    html = (out / "index.html").read_text()
    md = (out / "index.md").read_text()
    for name in pngs:
        assert f'src="{name}.png"' in html and f'src="{name}.png"' in md
    assert "sms.broken" in html and "sms.broken" in md  # listed under "Not rendered"


def test_gallery_reaches_templates_that_need_arguments(gallery_run):
    _, _, out = gallery_run
    phone = Phone(seed=0)
    phone.launch(SMS)
    main = (out / "sms.main.png").read_bytes()
    assert main == phone.screenshot()  # same seed, same launch screen
    assert (out / "sms.thread.png").read_bytes() != main
    assert (out / "sms.message_menu.png").read_bytes() != (out / "sms.thread_menu.png").read_bytes()
