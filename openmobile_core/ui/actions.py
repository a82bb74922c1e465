"""The Qwen3-VL ``mobile_use`` action space: a validated action type, grid mapping and tool-call text.

Coordinates live on a 0–999 grid (the tool block tells the model "The screen's resolution is 999x999").
One divisor, ``GRID_MAX`` = 999, maps both ways: ``pixel = round(g / 999 * (size - 1))`` and
``g = round(pixel / (size - 1) * 999)``. Grid 0 is the first pixel, grid 999 the last one, and a
grid → pixel → grid round trip is exact on any screen at least 1000 pixels wide and tall.
"""

from __future__ import annotations

import json
import re
from dataclasses import asdict, dataclass
from typing import Any, Literal

from openmobile_core.errors import ActionError

GRID_MAX = 999

ActionType = Literal["click", "long_press", "swipe", "type", "answer", "system_button", "wait", "terminate"]
ACTION_TYPES: tuple[str, ...] = (
    "click",
    "long_press",
    "swipe",
    "type",
    "answer",
    "system_button",
    "wait",
    "terminate",
)
BUTTONS: tuple[str, ...] = ("Back", "Home", "Menu", "Enter")
STATUSES: tuple[str, ...] = ("success", "failure")


def grid_to_pixel(g: int, size: int) -> int:
    if not 0 <= g <= GRID_MAX:
        raise ActionError(f"grid coordinate {g} outside 0..{GRID_MAX}")
    return round(g / GRID_MAX * (size - 1))


def pixel_to_grid(p: int, size: int) -> int:
    p = min(max(p, 0), size - 1)
    return round(p / (size - 1) * GRID_MAX)


def _point(value: Any, name: str) -> tuple[int, int]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise ActionError(f"{name} must be [x, y], got {value!r}")
    try:
        x, y = (round(float(v)) for v in value)
    except (TypeError, ValueError):
        raise ActionError(f"{name} must hold two numbers, got {value!r}") from None
    for v in (x, y):
        if not 0 <= v <= GRID_MAX:
            raise ActionError(f"{name} {value!r} outside the 0..{GRID_MAX} grid")
    return (x, y)


@dataclass(frozen=True, slots=True)
class Action:
    """One mobile_use action; construct through the classmethods or ``from_arguments`` (both validate)."""

    type: ActionType
    coordinate: tuple[int, int] | None = None
    coordinate2: tuple[int, int] | None = None
    text: str | None = None
    time: float | None = None
    button: str | None = None
    status: str | None = None

    def __post_init__(self) -> None:
        _validate(self)

    # construction -------------------------------------------------------------------------
    @classmethod
    def click(cls, x: int, y: int) -> Action:
        return cls("click", coordinate=(x, y))

    @classmethod
    def long_press(cls, x: int, y: int, seconds: float = 1.0) -> Action:
        return cls("long_press", coordinate=(x, y), time=seconds)

    @classmethod
    def swipe(cls, x: int, y: int, x2: int, y2: int) -> Action:
        return cls("swipe", coordinate=(x, y), coordinate2=(x2, y2))

    @classmethod
    def type_text(cls, text: str) -> Action:
        return cls("type", text=text)

    @classmethod
    def answer(cls, text: str) -> Action:
        return cls("answer", text=text)

    @classmethod
    def system_button(cls, button: str) -> Action:
        return cls("system_button", button=button)

    @classmethod
    def wait(cls, seconds: float = 1.0) -> Action:
        return cls("wait", time=seconds)

    @classmethod
    def terminate(cls, status: str) -> Action:
        return cls("terminate", status=status)

    @classmethod
    def from_arguments(cls, arguments: dict[str, Any]) -> Action:
        """Build from the ``arguments`` object of a mobile_use tool call."""
        if not isinstance(arguments, dict):
            raise ActionError(f"arguments must be an object, got {type(arguments).__name__}")
        kind = arguments.get("action")
        if kind not in ACTION_TYPES:
            raise ActionError(f"unknown action {kind!r}; expected one of {', '.join(ACTION_TYPES)}")
        coord = arguments.get("coordinate")
        coord2 = arguments.get("coordinate2")
        seconds = arguments.get("time")
        if seconds is not None:
            try:
                seconds = float(seconds)
            except (TypeError, ValueError):
                raise ActionError(f"time must be a number, got {seconds!r}") from None
        text = arguments.get("text")
        if text is not None and not isinstance(text, str):
            text = str(text)
        return cls(
            kind,
            coordinate=_point(coord, "coordinate") if coord is not None else None,
            coordinate2=_point(coord2, "coordinate2") if coord2 is not None else None,
            text=text,
            time=seconds,
            button=arguments.get("button"),
            status=arguments.get("status"),
        )

    @classmethod
    def from_pixels(cls, kind: ActionType, size: tuple[int, int], **kw: Any) -> Action:
        """Build with pixel coordinates (``xy``/``xy2``) converted onto the grid."""
        w, h = size
        if "xy" in kw:
            x, y = kw.pop("xy")
            kw["coordinate"] = (pixel_to_grid(x, w), pixel_to_grid(y, h))
        if "xy2" in kw:
            x, y = kw.pop("xy2")
            kw["coordinate2"] = (pixel_to_grid(x, w), pixel_to_grid(y, h))
        return cls(kind, **kw)

    # views --------------------------------------------------------------------------------
    def arguments(self) -> dict[str, Any]:
        """The mobile_use ``arguments`` object, with only the fields this action type uses."""
        out: dict[str, Any] = {"action": self.type}
        if self.coordinate is not None:
            out["coordinate"] = list(self.coordinate)
        if self.coordinate2 is not None:
            out["coordinate2"] = list(self.coordinate2)
        if self.text is not None:
            out["text"] = self.text
        if self.time is not None:
            out["time"] = self.time
        if self.button is not None:
            out["button"] = self.button
        if self.status is not None:
            out["status"] = self.status
        return out

    def pixel(self, size: tuple[int, int]) -> tuple[int, int]:
        if self.coordinate is None:
            raise ActionError(f"{self.type} has no coordinate")
        return (grid_to_pixel(self.coordinate[0], size[0]), grid_to_pixel(self.coordinate[1], size[1]))

    def pixel2(self, size: tuple[int, int]) -> tuple[int, int]:
        if self.coordinate2 is None:
            raise ActionError(f"{self.type} has no coordinate2")
        return (grid_to_pixel(self.coordinate2[0], size[0]), grid_to_pixel(self.coordinate2[1], size[1]))

    def to_json(self) -> str:
        return json.dumps(self.arguments(), sort_keys=True, ensure_ascii=False)

    @classmethod
    def from_json(cls, text: str) -> Action:
        try:
            return cls.from_arguments(json.loads(text))
        except json.JSONDecodeError as exc:
            raise ActionError(f"action is not JSON: {exc}") from None

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


_REQUIRED: dict[str, tuple[str, ...]] = {
    "click": ("coordinate",),
    "long_press": ("coordinate",),
    "swipe": ("coordinate", "coordinate2"),
    "type": ("text",),
    "answer": ("text",),
    "system_button": ("button",),
    "wait": (),
    "terminate": ("status",),
}
_ALLOWED: dict[str, frozenset[str]] = {
    "click": frozenset({"coordinate"}),
    "long_press": frozenset({"coordinate", "time"}),
    "swipe": frozenset({"coordinate", "coordinate2"}),
    "type": frozenset({"text"}),
    "answer": frozenset({"text"}),
    "system_button": frozenset({"button"}),
    "wait": frozenset({"time"}),
    "terminate": frozenset({"status"}),
}


def _validate(action: Action) -> None:
    if action.type not in ACTION_TYPES:
        raise ActionError(f"unknown action {action.type!r}; expected one of {', '.join(ACTION_TYPES)}")
    present = {
        name
        for name in ("coordinate", "coordinate2", "text", "time", "button", "status")
        if getattr(action, name) is not None
    }
    missing = [name for name in _REQUIRED[action.type] if name not in present]
    if missing:
        raise ActionError(f"{action.type} needs {', '.join(missing)}")
    extra = present - _ALLOWED[action.type]
    if extra:
        raise ActionError(f"{action.type} does not take {', '.join(sorted(extra))}")
    for name in ("coordinate", "coordinate2"):
        value = getattr(action, name)
        if value is not None:
            _point(value, name)
    if action.button is not None and action.button not in BUTTONS:
        raise ActionError(f"unknown button {action.button!r}; expected one of {', '.join(BUTTONS)}")
    if action.status is not None and action.status not in STATUSES:
        raise ActionError(f"unknown status {action.status!r}; expected success or failure")
    if action.time is not None and not 0 <= action.time <= 60:
        raise ActionError(f"time {action.time} outside 0..60 seconds")


# tool-call text --------------------------------------------------------------------------------
_TOOL_CALL_RE = re.compile(r"<tool_call>\s*(.*?)\s*</tool_call>", re.DOTALL)


def format_tool_call(action: Action) -> str:
    body = {"name": "mobile_use", "arguments": action.arguments()}
    return f"<tool_call>\n{json.dumps(body, ensure_ascii=False)}\n</tool_call>"


def parse_tool_call(text: str) -> Action:
    """The action of the first ``<tool_call>`` block in a model reply."""
    match = _TOOL_CALL_RE.search(text)
    if not match:
        raise ActionError("no <tool_call>…</tool_call> block in the reply")
    try:
        body = json.loads(match.group(1))
    except json.JSONDecodeError as exc:
        raise ActionError(f"tool call is not JSON: {exc}") from None
    if not isinstance(body, dict) or body.get("name") != "mobile_use":
        raise ActionError(f"tool call must name mobile_use, got {body!r:.80}")
    return Action.from_arguments(body.get("arguments", {}))
