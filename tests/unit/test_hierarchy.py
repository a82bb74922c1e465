"""Parsing uiautomator2 hierarchy dumps."""

from __future__ import annotations

import pytest

from openmobile_core.errors import HierarchyParseError
from openmobile_core.ui.hierarchy import parse_hierarchy, topmost_at

XML = """<?xml version='1.0' encoding='UTF-8' standalone='yes' ?>
<hierarchy rotation="0">
  <node index="0" text="" resource-id="" class="android.widget.FrameLayout" package="com.android.settings"
        content-desc="" checkable="false" checked="false" clickable="false" enabled="true" focusable="false"
        focused="false" scrollable="false" long-clickable="false" password="false" selected="false"
        bounds="[0,0][1080,2400]">
    <node index="0" text="Wi-Fi" resource-id="com.android.settings:id/title" class="android.widget.TextView"
          package="com.android.settings" content-desc="" checkable="false" checked="false" clickable="true"
          enabled="true" focusable="true" focused="false" scrollable="false" long-clickable="false"
          password="false" selected="false" bounds="[0,200][1080,400]" />
    <node index="1" text="" resource-id="com.android.settings:id/switch" class="android.widget.Switch"
          package="com.android.settings" content-desc="Wi-Fi" checkable="true" checked="true" clickable="true"
          enabled="true" focusable="true" focused="false" scrollable="false" long-clickable="false"
          password="false" selected="false" bounds="[900,250][1040,350]" />
  </node>
</hierarchy>"""


def test_parses_nodes_flags_and_bounds():
    elements = parse_hierarchy(XML)
    assert len(elements) == 3
    title, switch = elements[1], elements[2]
    assert title.text == "Wi-Fi" and title.clickable and not title.checkable
    assert switch.checkable and switch.checked and switch.bounds.as_tuple() == (900, 250, 1040, 350)
    assert switch.depth == 1 and switch.path == "0/1"
    assert switch.label == "Wi-Fi"
    assert topmost_at(elements, 950, 300) == switch
    assert topmost_at(elements, 100, 300) == title
    assert topmost_at(elements, 100, 1000) is None


def test_signature_is_stable_and_tracks_checked_on_request():
    a = parse_hierarchy(XML)[2]
    b = parse_hierarchy(XML.replace('checked="true"', 'checked="false"'))[2]
    assert a.signature() == b.signature()
    assert a.signature(include_checked=True) != b.signature(include_checked=True)


@pytest.mark.parametrize(
    "bad",
    [
        "",
        "   ",
        "<hierarchy><node bounds='[0,0][1,1]'>",
        "<not-a-hierarchy/>",
        "<hierarchy><node index='x' bounds='[0,0][1,1]'/></hierarchy>",
        "<hierarchy><node index='0' bounds='0,0,1,1'/></hierarchy>",
        "<hierarchy><node index='0'/></hierarchy>",
        "\x00\x01garbage",
    ],
)
def test_malformed_xml_raises_typed_error(bad):
    with pytest.raises(HierarchyParseError):
        parse_hierarchy(bad)
