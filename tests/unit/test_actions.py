"""The mobile_use action type: validation, grid mapping, tool-call round trips."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from openmobile_core.errors import ActionError
from openmobile_core.ui.actions import (
    GRID_MAX,
    Action,
    format_tool_call,
    grid_to_pixel,
    parse_tool_call,
    pixel_to_grid,
)

EVERY_ACTION = [
    Action.click(10, 990),
    Action.long_press(500, 500, 2.0),
    Action.swipe(500, 800, 500, 200),
    Action.type_text('Buy "milk" & eggs\nplease'),
    Action.answer("The alarm is at 7:30"),
    *[Action.system_button(b) for b in ("Back", "Home", "Menu", "Enter")],
    Action.wait(2.0),
    Action.wait(),
    Action.terminate("success"),
    Action.terminate("failure"),
]


@pytest.mark.parametrize("action", EVERY_ACTION, ids=lambda a: a.type)
def test_every_action_round_trips_through_format_and_parse(action):
    assert parse_tool_call(format_tool_call(action)) == action
    assert Action.from_json(action.to_json()) == action


def test_tool_call_is_found_inside_prose():
    text = 'Thought: open it\nAction: tap Wi-Fi\n<tool_call>\n{"name": "mobile_use", "arguments": {"action": "click", "coordinate": [12, 34]}}\n</tool_call>'
    assert parse_tool_call(text) == Action.click(12, 34)


@pytest.mark.parametrize(
    "args, message",
    [
        ({"action": "fly"}, "unknown action"),
        ({"action": "click"}, "needs coordinate"),
        ({"action": "click", "coordinate": [1000, 5]}, "outside"),
        ({"action": "click", "coordinate": [5]}, r"\[x, y\]"),
        ({"action": "swipe", "coordinate": [1, 1]}, "needs coordinate2"),
        ({"action": "system_button", "button": "Power"}, "unknown button"),
        ({"action": "terminate", "status": "maybe"}, "unknown status"),
        ({"action": "type", "text": "x", "coordinate": [1, 1]}, "does not take"),
        ({"action": "wait", "time": "soon"}, "time must be a number"),
    ],
)
def test_invalid_actions_are_rejected(args, message):
    with pytest.raises(ActionError, match=message):
        Action.from_arguments(args)


@pytest.mark.parametrize(
    "text",
    [
        "no tool call here",
        "<tool_call>{not json}</tool_call>",
        '<tool_call>{"name": "other", "arguments": {}}</tool_call>',
    ],
)
def test_bad_tool_call_text_raises(text):
    with pytest.raises(ActionError):
        parse_tool_call(text)


@given(st.integers(0, GRID_MAX), st.sampled_from([1080, 2400, 1000, 1440]))
def test_grid_pixel_grid_is_exact(g, size):
    assert pixel_to_grid(grid_to_pixel(g, size), size) == g


def test_grid_ends_map_to_screen_edges():
    assert grid_to_pixel(0, 1080) == 0
    assert grid_to_pixel(GRID_MAX, 1080) == 1079
    assert pixel_to_grid(5000, 1080) == GRID_MAX
    assert Action.from_pixels("click", (1080, 2400), xy=(1079, 0)).coordinate == (999, 0)
