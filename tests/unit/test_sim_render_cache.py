"""The renderer's fast paths against the plain ones: the PNG writer is lossless, and the cache of
encoded frames by content gives exactly the bytes a cold render gives, for every screen a seeded walk
in each app reaches (screens revisited, dialogs, the keyboard, the clock's minute ticking)."""

from __future__ import annotations

import hashlib
import io
import random
from collections.abc import Iterator
from datetime import datetime

import numpy as np
import pytest
from PIL import Image

from openmobile_core.sim import render
from openmobile_core.sim.apps import user_packages
from openmobile_core.sim.phone import Phone
from openmobile_core.sim.records import Frame
from openmobile_core.sim.walk import random_walk

STEPS = 5  # per app: enough to revisit screens and open a dialog or the keyboard in most apps


def _walk_frames() -> Iterator[tuple[Frame, datetime]]:
    for package in user_packages():
        phone = Phone(seed=11)
        rng = random.Random(f"render-cache:{package}")
        phone.launch(package)
        for _ in range(STEPS):
            yield phone.frame(), phone.now()
            random_walk(phone, package, 1, rng)


@pytest.fixture(scope="module")
def frames() -> list[tuple[Frame, datetime]]:
    return list(_walk_frames())


@pytest.fixture(scope="module")
def cold(frames) -> list[tuple[bytes, str, bytes]]:
    """Per frame: its content key, the digest of its drawn pixels, and its PNG encoded afresh."""
    out = []
    for frame, now in frames:
        img = render.draw(frame, now)
        key = render.content_key(frame, now, True, 84)
        out.append((key, hashlib.sha1(img.tobytes()).hexdigest(), render.encode_png(img)))
    return out


def _pixels(png: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(png)) as img:
        assert img.format == "PNG" and img.mode == "RGB"
        return np.asarray(img)


def test_the_png_writer_is_lossless_and_decodes_as_a_standard_png(frames, cold):
    for (frame, now), (_, _, png) in list(zip(frames, cold, strict=True))[:: max(1, len(frames) // 8)]:
        assert png.startswith(b"\x89PNG\r\n\x1a\n")
        assert np.array_equal(_pixels(png), np.asarray(render.draw(frame, now)))
    # A non-RGB image is converted, not mis-encoded.
    grey = Image.new("L", (7, 3), 128)
    assert np.array_equal(_pixels(render.encode_png(grey)), np.asarray(grey.convert("RGB")))
    assert _pixels(render.blank_png()).max() == 0


def test_a_cached_frame_is_byte_identical_to_a_cold_render(frames, cold, monkeypatch):
    monkeypatch.setattr(render, "CACHE_FRAMES", 512)  # off by default (sim/render.py says why)
    fresh = [png for _, _, png in cold]
    render.clear_cache()
    warm = [render.render_png(frame, now) for frame, now in frames]  # hits where a screen repeats
    again = [render.render_png(frame, now) for frame, now in frames]  # every one a hit
    assert warm == fresh and again == fresh
    assert len(set(fresh)) > len(user_packages())  # the walks really reached different screens


def test_frames_with_one_key_draw_the_same_pixels(frames, cold):
    pixels_of: dict[bytes, str] = {}
    for key, digest, _ in cold:
        assert pixels_of.setdefault(key, digest) == digest, "one key, two different images"
    assert len(pixels_of) < len(frames)  # the walks revisit screens: the cache has hits to give
    # What the status bar shows is part of the key: the minute, wifi, battery.
    frame, now = frames[0]
    base = render.content_key(frame, now, True, 84)
    assert base != render.content_key(frame, now.replace(minute=(now.minute + 1) % 60), True, 84)
    assert base != render.content_key(frame, now, False, 84)
    assert base != render.content_key(frame, now, True, 83)
    assert base == render.content_key(frame, now.replace(second=(now.second + 30) % 60), True, 84)


def test_the_cache_is_bounded(frames, monkeypatch):
    monkeypatch.setattr(render, "CACHE_FRAMES", 3)
    render.clear_cache()
    for frame, now in frames[:10]:
        render.render_png(frame, now)
    assert len(render._cache) <= 3
    render.clear_cache()
