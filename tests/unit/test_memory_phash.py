"""pHash: imagehash's hash of the screenshot, status-bar masking, packed bit forms and popcount."""

from __future__ import annotations

import io
import random

import imagehash
import numpy as np
import pytest
from PIL import Image, ImageDraw

from openmobile_core.config import SIM_STATUS_BAR_FRACTION, MemoryConfig
from openmobile_core.errors import ImageDecodeError
from openmobile_core.memory import phash as P
from openmobile_core.sim import theme
from openmobile_core.sim.phone import Phone


def _png(image: Image.Image) -> bytes:
    buf = io.BytesIO()
    image.save(buf, format="PNG")
    return buf.getvalue()


def _screen(status_colour: tuple[int, int, int], body_seed: int = 1) -> Image.Image:
    rng = random.Random(body_seed)
    image = Image.new("RGB", (theme.WIDTH, theme.HEIGHT), (255, 255, 255))
    draw = ImageDraw.Draw(image)
    for _ in range(12):
        y = rng.randrange(theme.STATUS_H, theme.HEIGHT - 200)
        draw.rectangle((rng.randrange(0, 500), y, rng.randrange(600, 1080), y + 150), fill=(20, 20, 20))
    draw.rectangle((0, 0, theme.WIDTH, theme.STATUS_H - 1), fill=status_colour)
    return image


def test_hash_is_imagehash_phash_with_256_bits():
    image = _screen((0, 0, 0))
    value = P.phash_png(_png(image))
    assert value == str(imagehash.phash(image, hash_size=16))
    assert len(value) == 64 and P.hash_bits(16) == 256
    assert imagehash.hex_to_hash(value) == imagehash.phash(image, hash_size=16)
    assert len(P.phash_png(_png(image), hash_size=8)) == 16


def test_masking_makes_the_status_bar_irrelevant():
    dark, light = _screen((0, 0, 0)), _screen((250, 250, 250))
    assert P.phash_png(_png(dark), mask=True) == P.phash_png(_png(light), mask=True)
    assert P.phash_png(_png(dark)) != P.phash_png(_png(light))  # the mask is what made them equal
    assert P.status_bar_rows(theme.HEIGHT) == theme.STATUS_H
    assert P.phash_spec(16, True) == "phash16-mask" != P.phash_spec(16, False)


def test_the_status_bar_comes_from_config_with_the_simulators_as_default():
    assert MemoryConfig().status_bar_fraction == SIM_STATUS_BAR_FRACTION == theme.STATUS_H / theme.HEIGHT
    # Another device's status bar: a taller band painted out, and hashes kept under their own spec.
    taller = MemoryConfig(mask_status_bar=True, status_bar_fraction=0.1)
    assert P.status_bar_rows(2000, taller.status_bar_fraction) == 200
    assert P.phash_spec(16, True, 0.1) == "phash16-mask0.1" != P.phash_spec(16, True)
    dark, light = _screen((0, 0, 0)), _screen((250, 250, 250))
    ImageDraw.Draw(light).rectangle((0, 0, theme.WIDTH, 200), fill=(250, 250, 250))  # 200 rows, not 96
    assert P.phash_png(_png(dark), mask=True) != P.phash_png(_png(light), mask=True)
    assert P.phash_png(_png(dark), mask=True, mask_fraction=0.1) == P.phash_png(
        _png(light), mask=True, mask_fraction=0.1
    )


def test_the_memory_core_imports_nothing_from_the_simulator():
    import ast
    from pathlib import Path

    import openmobile_core.memory as memory

    found = []
    for path in Path(memory.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            found += [f"{path.name}: {n}" for n in names if n.startswith("openmobile_core.sim")]
    assert found == []


def test_masked_hash_ignores_the_simulated_clock():
    phone = Phone(seed=0)
    phone.launch("com.android.settings")
    before = phone.screenshot()
    state = phone.frame().state_id
    for _ in range(13):  # 13 inputs × 5 s: the status-bar clock moves on a minute
        phone.swipe(10, 10, 12, 12)  # too short to scroll: the screen itself does not change
    assert phone.frame().state_id == state
    after = phone.screenshot()
    assert before != after
    assert P.phash_png(before, mask=True) == P.phash_png(after, mask=True)


def test_unreadable_bytes_raise_a_typed_error():
    with pytest.raises(ImageDecodeError):
        P.phash_png(b"not a png")
    with pytest.raises(ImageDecodeError):
        P.phash_png(_png(_screen((0, 0, 0)))[:200])


@pytest.mark.parametrize("nbits", [256, 64, 25, 100])
def test_packed_forms_agree_with_python_ints(nbits):
    rng = random.Random(nbits)
    values = [rng.getrandbits(nbits) for _ in range(50)] + [0, (1 << nbits) - 1]
    hexes = [f"{v:0{P.hex_digits(nbits)}x}" for v in values]
    words = P.pack_words(hexes, nbits)
    bits = P.unpack_bits(hexes, nbits)
    assert words.dtype == np.uint64 and words.shape == (len(values), P.words_per_hash(nbits))
    assert bits.shape == (len(values), nbits)
    for v, row in zip(values, bits, strict=True):
        assert int("".join(map(str, row)), 2) == v
    d = P.hamming_rows(words[:, None, :], words[None, :, :])
    for i in range(0, len(values), 7):
        for j in range(0, len(values), 5):
            assert d[i, j] == (values[i] ^ values[j]).bit_count() == P.hamming_hex(hexes[i], hexes[j])


def test_pack_rejects_bad_hashes():
    with pytest.raises(ValueError):
        P.pack_words(["g" * 64], 256)
    with pytest.raises(ValueError):
        P.pack_words(["f" * 65], 256)
    with pytest.raises(ValueError, match="more than 25 bits"):
        P.pack_words(["3ffffff"], 25)  # 26 bits set
    assert P.pack_words(["1ffffff"], 25).shape == (1, 1)
    assert P.pack_words(["1"], 256)[0, -1] == 1  # short strings are zero-padded


def test_popcount_table_matches_bitwise_count():
    rng = np.random.default_rng(0)
    words = rng.integers(0, 2**63, size=(100, 4), dtype=np.uint64) * np.uint64(2) + np.uint64(1)
    expected = np.array([[bin(int(w)).count("1") for w in row] for row in words])
    assert np.array_equal(P.popcount_table(words), expected)
    assert np.array_equal(P.popcount(words), expected)
    assert P.similarity(12, 256) == 1 - 12 / 256
