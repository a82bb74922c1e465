"""The simulator's icons: each a few Pillow shapes around a centre, looked up by name (no font glyphs)."""

from __future__ import annotations

import math
from collections.abc import Callable

from PIL import ImageDraw

Color = tuple[int, int, int]
W = 7  # the stroke width most icons use


def _back(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.line([(cx + r, cy), (cx - r, cy)], fill=color, width=W)
    d.line([(cx - r, cy), (cx, cy - r)], fill=color, width=W)
    d.line([(cx - r, cy), (cx, cy + r)], fill=color, width=W)


def _plus(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.line([(cx - r, cy), (cx + r, cy)], fill=color, width=W + 2)
    d.line([(cx, cy - r), (cx, cy + r)], fill=color, width=W + 2)


def _more(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    for dy in (-r, 0, r):
        d.ellipse([cx - 7, cy + dy - 7, cx + 7, cy + dy + 7], fill=color)


def _search(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.ellipse([cx - r, cy - r, cx + r // 3, cy + r // 3], outline=color, width=W)
    d.line([(cx + r // 4, cy + r // 4), (cx + r, cy + r)], fill=color, width=W)


def _delete(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.rectangle([cx - r * 2 // 3, cy - r // 2, cx + r * 2 // 3, cy + r], outline=color, width=W - 2)
    d.line([(cx - r, cy - r // 2 - 8), (cx + r, cy - r // 2 - 8)], fill=color, width=W - 2)


def _edit(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.line([(cx - r, cy + r), (cx + r, cy - r)], fill=color, width=W + 4)
    d.line([(cx - r, cy + r), (cx - r + 4, cy + r - 14)], fill=color, width=4)


def _check(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.line([(cx - r, cy), (cx - r // 3, cy + r * 2 // 3), (cx + r, cy - r * 2 // 3)], fill=color, width=W)


def _close(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.line([(cx - r, cy - r), (cx + r, cy + r)], fill=color, width=W)
    d.line([(cx - r, cy + r), (cx + r, cy - r)], fill=color, width=W)


def _star(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    pts = []
    for i in range(10):
        rad = r if i % 2 == 0 else r // 2
        a = math.pi / 2 + i * math.pi / 5
        pts.append((cx + rad * math.cos(a), cy - rad * math.sin(a)))
    d.polygon(pts, outline=color, width=4)


def _send(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.polygon([(cx - r, cy - r), (cx + r, cy), (cx - r, cy + r), (cx - r // 2, cy)], fill=color)


def _person(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.ellipse([cx - r // 2, cy - r, cx + r // 2, cy], fill=color)
    d.pieslice([cx - r, cy + 4, cx + r, cy + 2 * r], 180, 360, fill=color)


def _folder(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.rectangle([cx - r, cy - r // 2, cx + r, cy + r * 2 // 3], fill=color)
    d.rectangle([cx - r, cy - r * 3 // 4, cx - r // 4, cy - r // 2], fill=color)


def _file(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.rectangle([cx - r * 2 // 3, cy - r, cx + r * 2 // 3, cy + r], outline=color, width=5)
    for k in (-1, 0, 1):
        d.line([(cx - r // 3, cy + k * r // 3), (cx + r // 3, cy + k * r // 3)], fill=color, width=3)


def _clock(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.ellipse([cx - r, cy - r, cx + r, cy + r], outline=color, width=W - 2)
    d.line([(cx, cy), (cx, cy - r * 2 // 3)], fill=color, width=5)
    d.line([(cx, cy), (cx + r // 2, cy)], fill=color, width=5)


def _calendar(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.rectangle([cx - r, cy - r * 3 // 4, cx + r, cy + r], outline=color, width=5)
    d.line([(cx - r, cy - r // 4), (cx + r, cy - r // 4)], fill=color, width=5)


def _settings(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.ellipse([cx - r, cy - r, cx + r, cy + r], outline=color, width=W + 3)
    d.ellipse([cx - r // 3, cy - r // 3, cx + r // 3, cy + r // 3], fill=color)


def _phone(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.rounded_rectangle([cx - r // 2, cy - r, cx + r // 2, cy + r], radius=8, outline=color, width=5)


def _message(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    d.rounded_rectangle([cx - r, cy - r * 3 // 4, cx + r, cy + r // 2], radius=12, outline=color, width=5)
    d.polygon([(cx - r // 2, cy + r // 2), (cx - r // 2, cy + r), (cx, cy + r // 2)], fill=color)


def _filter(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    for k, frac in enumerate((1.0, 0.66, 0.33)):
        y = cy - r // 2 + k * r // 2
        d.line([(cx - int(r * frac), y), (cx + int(r * frac), y)], fill=color, width=5)


def _wifi(d: ImageDraw.ImageDraw, cx: int, cy: int, r: int, color: Color) -> None:
    for k in (1, 2, 3):
        rr = r * k // 3
        d.arc([cx - rr, cy - rr, cx + rr, cy + rr], 225, 315, fill=color, width=5)


ICONS: dict[str, Callable[[ImageDraw.ImageDraw, int, int, int, Color], None]] = {
    "back": _back,
    "plus": _plus,
    "add": _plus,
    "more": _more,
    "search": _search,
    "delete": _delete,
    "trash": _delete,
    "edit": _edit,
    "check": _check,
    "done": _check,
    "save": _check,
    "close": _close,
    "clear": _close,
    "star": _star,
    "send": _send,
    "person": _person,
    "contact": _person,
    "folder": _folder,
    "file": _file,
    "note": _file,
    "clock": _clock,
    "alarm": _clock,
    "timer": _clock,
    "calendar": _calendar,
    "event": _calendar,
    "settings": _settings,
    "gear": _settings,
    "phone": _phone,
    "call": _phone,
    "message": _message,
    "sms": _message,
    "chat": _message,
    "filter": _filter,
    "sort": _filter,
    "wifi": _wifi,
}


def draw_icon(d: ImageDraw.ImageDraw, rect: tuple[int, int, int, int], name: str, color: Color) -> bool:
    """Draw the icon ``name`` centred in ``rect``; False when there is no such icon."""
    draw = ICONS.get(name)
    if draw is None:
        return False
    x1, y1, x2, y2 = rect
    draw(d, (x1 + x2) // 2, (y1 + y2) // 2, min(x2 - x1, y2 - y1) // 4, color)
    return True
