"""The screen template data files: every app's templates load, and a bad file fails at app construction."""

from __future__ import annotations

import json
import random
from datetime import datetime
from pathlib import Path

import pytest

from openmobile_core.sim.app import App, Ctx, load_templates
from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.system import SystemApp

GOOD = {
    "main": {"title": "Main", "kind": "list", "funcs": [["open", "Row", "Open a row"]]},
    "pick": {
        "title": "Pick",
        "kind": "dialog",
        "overlay": True,
        "activity": ".PickActivity",
        "funcs": [["option", "Option", "Choose one"], ["shown", "Value", "What is chosen", "data"]],
    },
}


def _app(path: Path, screens: tuple[str, ...] = ("main", "pick")) -> App:
    class Tiny(App):
        package = "com.example.tiny"
        key = "tiny"
        label = "Tiny"

        def templates_path(self) -> Path:
            return path

        def initial_state(self, rng: random.Random, now: datetime) -> None:
            return None

        def register(self) -> None:
            for id in screens:

                @self.screen(id)
                def build(c: Ctx) -> None:
                    c.ui.app_bar(c.screen.title)

    return Tiny()


def _write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / f"templates_{len(list(tmp_path.iterdir()))}.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def test_a_template_file_fills_the_screen_defs(tmp_path):
    app = _app(_write(tmp_path, GOOD))
    main, pick = app.screens["main"], app.screens["pick"]
    assert (main.title, main.kind, main.activity, main.overlay) == ("Main", "list", ".MainActivity", False)
    assert (pick.activity, pick.overlay) == (".PickActivity", True)
    assert [(f.id, f.label, f.type) for f in pick.functionalities] == [
        ("tiny.pick.option", "Option", "functionality"),
        ("tiny.pick.shown", "Value", "data"),
    ]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d["main"].update(colour="red"), "unknown keys ['colour']"),
        (lambda d: d["main"].pop("kind"), "missing keys ['kind']"),
        (lambda d: d["main"].update(kind="carousel"), "kind 'carousel' is not one of"),
        (lambda d: d["main"].update(funcs=[["open", "Row"]]), "a functionality is [id, label"),
        (lambda d: d["main"].update(funcs=[["a", "A", "a", "info"]]), "a functionality is [id, label"),
        (lambda d: d["main"].update(funcs=[["a", "A", "a"], ["a", "B", "b"]]), "declared twice"),
        (lambda d: d.update(extra=dict(d["main"])), "no screen registers the templates ['extra']"),
        (lambda d: d.pop("pick"), "no template 'pick'"),
    ],
)
def test_a_bad_template_file_is_a_clear_error_at_construction(tmp_path, change, message):
    data = json.loads(json.dumps(GOOD))
    change(data)
    path = _write(tmp_path, data)
    with pytest.raises(ValueError) as info:
        _app(path)
    assert message in str(info.value) and str(path) in str(info.value)


def test_an_unreadable_template_file_names_itself(tmp_path):
    path = tmp_path / "templates.json"
    path.write_text("{not json", encoding="utf-8")
    with pytest.raises(ValueError, match="cannot read the screen templates"):
        _app(path)


def test_every_app_declares_exactly_its_templates_in_file_order():
    for app in [*all_apps(), SystemApp()]:
        templates = load_templates(app.templates_path())
        assert list(templates) == list(app.screens), app.key
        for id, screen in app.screens.items():
            assert [f.id for f in screen.functionalities] == [
                f"{app.key}.{id}.{local}" for local, *_ in templates[id].funcs
            ]


def test_the_app_entry_declares_the_identity_and_is_no_template(tmp_path):
    identity = {"package": "com.example.other", "key": "other", "label": "Other", "icon_color": [1, 2, 3]}
    app = _app(_write(tmp_path, {"app": identity, **GOOD}))
    assert (app.package, app.key, app.label, app.icon_color) == (
        "com.example.other",
        "other",
        "Other",
        (1, 2, 3),
    )
    assert (app.launch_screen, app.main_activity) == ("main", ".MainActivity")
    assert (
        list(app.screens) == ["main", "pick"]
        and app.screens["main"].functionalities[0].id == "other.main.open"
    )


@pytest.mark.parametrize(
    ("identity", "message"),
    [
        ({"package": "p", "key": "k"}, "missing keys ['label']"),
        ({"package": "p", "key": "k", "label": "L", "colour": "red"}, "unknown keys ['colour']"),
        ({"package": "p", "key": "k", "label": 3}, "must be strings"),
        ({"package": "p", "key": "k", "label": "L", "icon_color": [1, 2]}, "icon_color must be"),
        ({"package": "p", "key": "k", "label": "L", "icon_color": [1, 2, 300]}, "icon_color must be"),
    ],
)
def test_a_bad_app_entry_is_a_clear_error_at_construction(tmp_path, identity, message):
    path = _write(tmp_path, {"app": identity, **GOOD})
    with pytest.raises(ValueError) as info:
        _app(path)
    assert message in str(info.value) and str(path) in str(info.value)
