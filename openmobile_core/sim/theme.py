"""Screen geometry, colours, type sizes and text measuring shared by the layout helpers, the renderer
and the apps, with the English month and weekday names the apps show."""

from __future__ import annotations

from functools import lru_cache

from PIL import ImageFont

WIDTH = 1080
HEIGHT = 2400
STATUS_H = 96
APPBAR_H = 168
NAV_H = 96
CONTENT_TOP = STATUS_H + APPBAR_H
CONTENT_BOTTOM = HEIGHT - NAV_H
KEYBOARD_H = 820
MARGIN = 48

ROW_H = 168
ROW1_H = 144

BG = (255, 255, 255)
SURFACE = (243, 244, 248)
TEXT = (28, 28, 32)
TEXT2 = (96, 98, 108)
DIVIDER = (224, 225, 230)
SCRIM = (0, 0, 0)
PRIMARY = (26, 115, 232)
ON_PRIMARY = (255, 255, 255)
DANGER = (200, 40, 40)
SWITCH_OFF = (190, 190, 196)
KEYBOARD_BG = (232, 234, 237)
KEY_BG = (255, 255, 255)

TITLE = 56
BODY = 44
SMALL = 36
TINY = 30


@lru_cache(maxsize=32)
def font(size: int) -> ImageFont.FreeTypeFont:
    # Pillow's bundled scalable font: identical on every machine, no system fonts needed.
    return ImageFont.load_default(size=size)  # type: ignore[return-value]


def text_width(text: str, size: int) -> int:
    return int(font(size).getlength(text))


def wrap(text: str, size: int, width: int) -> list[str]:
    """``text`` broken at spaces into lines that fit ``width`` pixels, each newline starting a new
    line (the renderer itself only breaks at newlines)."""
    lines: list[str] = []
    for para in text.split("\n"):
        line = ""
        for word in para.split(" "):
            trial = f"{line} {word}" if line else word
            if line and text_width(trial, size) > width:
                lines.append(line)
                line = word
            else:
                line = trial
        lines.append(line)
    return lines


MONTH_NAMES = [
    "January",
    "February",
    "March",
    "April",
    "May",
    "June",
    "July",
    "August",
    "September",
    "October",
    "November",
    "December",
]
WEEKDAY_NAMES = ["Monday", "Tuesday", "Wednesday", "Thursday", "Friday", "Saturday", "Sunday"]
