"""Screenshot preparation: downscaling, data URLs, the red action box, and a clear error for bad bytes."""

from __future__ import annotations

import base64
import io

import pytest
from PIL import Image

from openmobile_core.errors import ImageDecodeError
from openmobile_core.llm.images import draw_action_box, image_size, png_data_url, prepare_png
from openmobile_core.ui.element import Bounds


def _png(w: int, h: int) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (w, h), (255, 255, 255)).save(buf, format="PNG")
    return buf.getvalue()


def test_prepare_keeps_small_images_and_downscales_large_ones_keeping_aspect():
    small = _png(100, 200)
    assert prepare_png(small, 1280) is small
    out = prepare_png(_png(1080, 2400), 1280)
    assert image_size(out) == (576, 1280)


def test_data_url_round_trips():
    png = _png(3, 3)
    url = png_data_url(png)
    assert url.startswith("data:image/png;base64,")
    assert base64.b64decode(url.split(",", 1)[1]) == png


def test_action_box_is_red_on_the_outline_only():
    boxed = Image.open(io.BytesIO(draw_action_box(_png(1080, 2400), Bounds(100, 200, 500, 400)))).convert(
        "RGB"
    )
    assert boxed.getpixel((100, 300)) == (255, 0, 0)  # left edge
    assert boxed.getpixel((300, 200)) == (255, 0, 0)  # top edge
    assert boxed.getpixel((300, 300)) == (255, 255, 255)  # inside untouched
    assert boxed.getpixel((50, 50)) == (255, 255, 255)  # outside untouched


def test_action_box_clamps_bounds_off_screen():
    boxed = Image.open(io.BytesIO(draw_action_box(_png(100, 100), Bounds(-50, 90, 400, 300)))).convert("RGB")
    assert boxed.getpixel((0, 95)) == (255, 0, 0)


def test_corrupt_screenshot_is_a_typed_error():
    with pytest.raises(ImageDecodeError, match="not a readable image"):
        prepare_png(b"\x89PNG not really", 100)
