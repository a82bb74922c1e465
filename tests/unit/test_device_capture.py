"""device.capture: the blank-screenshot test against a full decode, re-reads of bad captures, typed
errors past the bound, and the crash / ANR dialogs told apart."""

from __future__ import annotations

import io
import random

import pytest
from PIL import Image

from openmobile_core.config import SimConfig
from openmobile_core.device.capture import capture, is_blank_png, raise_if_app_dialog, system_dialog
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import (
    AppCrashedError,
    AppNotRespondingError,
    BlankScreenshotError,
    HierarchyParseError,
)
from openmobile_core.ui.hierarchy import parse_hierarchy

SETTINGS = "com.android.settings"


def _png(image: Image.Image, **options) -> bytes:
    buf = io.BytesIO()
    image.save(buf, "PNG", **options)
    return buf.getvalue()


def _reference(png: bytes) -> bool:
    with Image.open(io.BytesIO(png)) as image:
        extrema = image.getextrema()
    bands = extrema if isinstance(extrema[0], tuple) else (extrema,)
    return all(low == high for low, high in bands)


def test_blank_check_agrees_with_a_full_decode():
    rng = random.Random(5)
    cases = []
    for mode, colour in (("RGB", (10, 20, 30)), ("RGBA", (255, 255, 255, 255)), ("L", 0), ("RGB", (0, 0, 0))):
        for level in (0, 1, 6, 9):
            cases.append(_png(Image.new(mode, (320, 480), colour), compress_level=level))
    for _ in range(12):  # one pixel off, anywhere (top rows, or below what the fast path reads)
        image = Image.new("RGB", (320, 480), (200, 200, 200))
        image.putpixel((rng.randrange(320), rng.choice([0, 5, 200, 479])), (199, 200, 200))
        cases.append(_png(image, compress_level=rng.choice([1, 6])))
    cases.append(SimDevice().screenshot())
    cases.append(_png(Image.new("P", (64, 64), 3)))
    cases.append(_png(Image.new("RGB", (64, 64), (1, 2, 3)), optimize=True))
    for png in cases:
        assert is_blank_png(png) == _reference(png)
    assert sum(is_blank_png(p) for p in cases) == 18  # the one-colour ones


class Flaky(SimDevice):
    """A phone whose first ``bad`` hierarchy dumps and screenshots are broken."""

    def __init__(self, bad_xml: int = 0, bad_png: int = 0) -> None:
        super().__init__()
        self.bad_xml, self.bad_png = bad_xml, bad_png

    def wait_until_stable(self, timeout: float = 5.0) -> str:
        if self.bad_xml:
            self.bad_xml -= 1
            return '<?xml version="1.0"?><hierarchy rotation="0"/>'  # parses, but no nodes
        return super().wait_until_stable(timeout)

    def screenshot(self) -> bytes:
        if self.bad_png:
            self.bad_png -= 1
            return _png(Image.new("RGB", (1080, 2400), (0, 0, 0)))
        return super().screenshot()


def test_bad_reads_are_read_again_then_raise_a_transient_typed_error():
    good = capture(Flaky(bad_xml=2, bad_png=2), 1.0, reads=3)
    assert good.elements and not is_blank_png(good.screenshot)
    with pytest.raises(HierarchyParseError, match="no nodes") as caught:
        capture(Flaky(bad_xml=3), 1.0, reads=3)
    assert caught.value.transient
    with pytest.raises(BlankScreenshotError) as blank:
        capture(Flaky(bad_png=3), 1.0, reads=3)
    assert blank.value.transient


def test_crash_and_anr_dialogs_are_told_apart_from_screens():
    for knobs, kind, error in (
        (SimConfig(crash_rate=1.0), "crash", AppCrashedError),
        (SimConfig(anr_rate=1.0), "anr", AppNotRespondingError),
    ):
        device = SimDevice(config=knobs)
        device.launch_app(SETTINGS)
        elements = parse_hierarchy(device.hierarchy())
        assert system_dialog(elements) is None
        raise_if_app_dialog(elements, "start")  # an app screen: nothing raised
        device.tap(540, 400)
        elements = parse_hierarchy(device.hierarchy())
        assert system_dialog(elements) == kind
        with pytest.raises(error) as caught:
            raise_if_app_dialog(elements, "step 0")
        assert caught.value.transient
