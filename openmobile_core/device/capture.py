"""A valid capture of a settled screen: a stable, parseable, non-empty hierarchy and a non-blank
screenshot, re-read within a bound, with typed transient errors when the device keeps giving bad
reads; and the system's app-crash / ANR dialogs told apart from the app's own screens.

Explore and rollout both observe through ``capture``, so a blank frame or a torn hierarchy dump is
never recorded as a screen (issue 17, docs/reliability/faults-device.md).
"""

from __future__ import annotations

import io
import struct
import zlib
from dataclasses import dataclass
from typing import Literal

from PIL import Image

from openmobile_core.device.base import Device
from openmobile_core.errors import (
    AppCrashedError,
    AppNotRespondingError,
    BlankScreenshotError,
    HierarchyParseError,
    ImageDecodeError,
)
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy
from openmobile_core.ui.png import check_png

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
# Bytes per pixel of 8-bit PNG colour types (grey, RGB, palette, grey+alpha, RGBA).
_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}
# Android's system UI draws these dialogs (package "android"); their texts say which one it is.
SYSTEM_PACKAGE = "android"
_ANR_TEXTS = ("isn't responding", "is not responding")
_CRASH_TEXTS = ("keeps stopping", "has stopped")

DialogKind = Literal["crash", "anr"]


@dataclass(frozen=True, slots=True)
class Capture:
    hierarchy: str
    elements: tuple[UIElement, ...]
    screenshot: bytes


def capture(device: Device, stable_timeout: float, reads: int = 3) -> Capture:
    """The settled screen of ``device``. A malformed or empty dump, or a blank screenshot, is read
    again (up to ``reads`` times each); past that a transient ``HierarchyParseError`` or
    ``BlankScreenshotError`` (the caller replays its session or episode)."""
    bad_xml: HierarchyParseError | None = None
    for _ in range(reads):
        xml = device.wait_until_stable(timeout=stable_timeout)
        try:
            elements = tuple(parse_hierarchy(xml))
        except HierarchyParseError as exc:
            bad_xml = exc
            continue
        if not elements:
            bad_xml = HierarchyParseError("hierarchy dump has no nodes")
            continue
        for _ in range(reads):
            png = device.screenshot()
            check_png(png, f"{device.serial}: screenshot")  # a cut-off PNG is refused before it is stored
            if not is_blank_png(png):
                return Capture(xml, elements, png)
        raise BlankScreenshotError(
            f"{device.serial}: screenshot stayed blank (one colour) over {reads} reads", transient=True
        )
    raise HierarchyParseError(
        f"{device.serial}: hierarchy stayed malformed over {reads} reads: {bad_xml}", transient=True
    )


def system_dialog(elements: tuple[UIElement, ...] | list[UIElement]) -> DialogKind | None:
    """``"crash"`` or ``"anr"`` when the system's 'keeps stopping' / 'isn't responding' dialog is up."""
    texts = [e.text.lower() for e in elements if e.package == SYSTEM_PACKAGE and e.text]
    if any(t in text for text in texts for t in _ANR_TEXTS):
        return "anr"
    if any(t in text for text in texts for t in _CRASH_TEXTS):
        return "crash"
    return None


def raise_if_app_dialog(elements: tuple[UIElement, ...] | list[UIElement], where: str) -> None:
    """A crash or ANR dialog is a device fault, not a screen of the app: raise its typed error."""
    kind = system_dialog(elements)
    if kind == "crash":
        raise AppCrashedError(f"{where}: the app crashed (system 'keeps stopping' dialog)")
    if kind == "anr":
        raise AppNotRespondingError(f"{where}: the app stopped responding (system ANR dialog)")


def is_blank_png(png: bytes) -> bool:
    """Whether ``png`` is a single-colour image (a capture of no frame). Exact; cheap for real
    screens: the first rows are read from the compressed stream and a screen with anything drawn
    there (a status bar) is answered without decoding the whole image."""
    if not png.startswith(PNG_MAGIC):
        raise ImageDecodeError(f"screenshot is not a PNG ({png[:8]!r})", transient=True)
    if _top_rows_vary(png):
        return False  # the full decode below only for images whose top rows are one colour
    try:
        with Image.open(io.BytesIO(png)) as image:
            extrema = image.getextrema()
    except Exception as exc:
        raise ImageDecodeError(f"screenshot does not decode: {exc}", transient=True) from None
    bands = extrema if isinstance(extrema[0], tuple) else (extrema,)
    return all(low == high for low, high in bands)  # type: ignore[misc]


def _top_rows_vary(png: bytes, rows: int = 160) -> bool:
    """True when the first ``rows`` rows are certainly not one colour (False: unknown, decode).

    Works on the filtered rows without undoing the filters: in a one-colour image every filter type
    (none, sub, up, average, paeth) gives a row whose pixels after the first are all equal bytes,
    so a row where they differ proves a second colour."""
    try:
        width, _height, depth, colour, interlace = struct.unpack(">IIBBxxB", png[16:29])
        if png[12:16] != b"IHDR" or depth != 8 or interlace or colour not in _CHANNELS:
            return False
        bpp = _CHANNELS[colour]
        stride = 1 + width * bpp
        inflate = zlib.decompressobj()
        out = b""
        pos = 8
        while pos + 8 <= len(png) and len(out) < rows * stride:
            (size,) = struct.unpack(">I", png[pos : pos + 4])
            kind = png[pos + 4 : pos + 8]
            if kind == b"IDAT":
                out += inflate.decompress(png[pos + 8 : pos + 8 + size], rows * stride - len(out))
            elif kind == b"IEND":
                break
            pos += 12 + size
    except (struct.error, zlib.error):
        return False
    for r in range(len(out) // stride):
        pixels = out[r * stride + 1 + bpp : (r + 1) * stride]  # the filter byte and first pixel left out
        if pixels[bpp:] != pixels[:-bpp]:
            return True
    return False
