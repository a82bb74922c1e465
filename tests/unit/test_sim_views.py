"""View kinds: one closed set, checked on construction, each drawn by exactly one entry of the
renderer's tables and serialised by the XML dump's window table."""

from __future__ import annotations

from datetime import datetime

import pytest

from openmobile_core.sim import render, xmldump
from openmobile_core.sim.records import Frame, Layer
from openmobile_core.sim.views import VIEW_KINDS, View

# Kinds that draw nothing themselves: their children are drawn.
PLAIN = {"root", "content", "group", "popup_layer"}


def test_an_unknown_view_kind_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown view kind 'buton'"):
        View("buton", "android.widget.Button", (0, 0, 10, 10))  # type: ignore[arg-type]


def test_every_kind_has_one_drawer_or_is_a_plain_container():
    drawn = set(render._DRAW)
    containers = set(render._CONTAINERS)
    assert not drawn & containers
    assert drawn | containers | PLAIN == VIEW_KINDS
    assert not (drawn | containers) & PLAIN


def _frame(*layers: Layer) -> Frame:
    return Frame(
        layers=list(layers),
        keyboard=False,
        package="pkg",
        activity="pkg/.Main",
        screen=None,  # type: ignore[arg-type]
        state_id="x",
        functionality_ids=(),
        dark=False,
    )


def test_a_dialog_window_dumps_its_card_not_its_scrim_and_the_scrim_dims():
    card = View("dialog", "android.widget.FrameLayout", (100, 800, 980, 1400), rid="pkg:id/card")
    scrim = View("scrim", "android.view.View", (0, 0, 1080, 2400), children=[card])
    plain = View("root", "android.widget.FrameLayout", (0, 0, 1080, 2400))
    with_dialog = _frame(Layer(plain, "pkg"), Layer(scrim, "pkg", modal=True))
    xml = xmldump.dump(with_dialog)
    assert xml.count("<node ") == 2
    assert 'resource-id="pkg:id/card"' in xml and 'class="android.view.View"' not in xml
    now = datetime(2026, 1, 1, 9, 0)
    assert render.render_png(with_dialog, now) != render.render_png(_frame(Layer(plain, "pkg")), now)
