"""Synthetic screenshots for tests that need screens telling apart (or not) by their perceptual hash."""

from __future__ import annotations

import io

from PIL import Image, ImageDraw


def pattern_png(pattern: int, *, dot: bool = False) -> bytes:
    """A 216×480 PNG of six bands: band ``i`` is a black bar when bit ``i`` of ``pattern`` is set,
    else a shifted blue one, so distinct patterns hash apart; ``dot`` adds one pixel of noise (the
    same pHash, other bytes)."""
    image = Image.new("RGB", (216, 480), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    for i in range(6):
        if pattern >> i & 1:
            draw.rectangle((0, 40 + i * 70, 216, 90 + i * 70), fill=(0, 0, 0))
        else:
            draw.rectangle((20 * i, 40 + i * 70, 100 + 20 * i, 90 + i * 70), fill=(30, 30, 200))
    if dot:
        draw.point((200, 470), fill=(254, 254, 254))
    buf = io.BytesIO()
    image.save(buf, format="PNG")
    return buf.getvalue()
