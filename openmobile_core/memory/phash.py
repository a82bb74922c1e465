"""Perceptual hashes of screenshots: ``imagehash.phash`` with optional status-bar masking, as hex
strings (the stored form) and as packed bit arrays (the form the vectorised dedup works on).

A hash of ``hash_size`` has ``hash_size ** 2`` bits; its hex string is imagehash's (first bit most
significant, zero-padded to ``ceil(bits / 4)`` hex digits), so ``imagehash.hex_to_hash`` reads it too.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import imagehash
import numpy as np
from PIL import Image, ImageDraw, UnidentifiedImageError

from openmobile_core.config import SIM_STATUS_BAR_FRACTION
from openmobile_core.errors import ImageDecodeError

DEFAULT_HASH_SIZE = 16
# The status bar's share of the screen height (``memory.status_bar_fraction``; default the simulated
# phone's); on any resolution that share of the height is masked.
STATUS_BAR_FRACTION = SIM_STATUS_BAR_FRACTION
MASK_COLOUR = (0, 0, 0)


def hash_bits(hash_size: int = DEFAULT_HASH_SIZE) -> int:
    return hash_size * hash_size


def hex_digits(nbits: int) -> int:
    return (nbits + 3) // 4


def phash_spec(
    hash_size: int = DEFAULT_HASH_SIZE, mask_status_bar: bool = False, fraction: float = STATUS_BAR_FRACTION
) -> str:
    """A short tag naming how a hash was computed, e.g. ``phash16``, ``phash16-mask`` (the default
    status bar) or ``phash16-mask0.05``: hashes of different specs are never compared (the store
    keeps them apart)."""
    if not mask_status_bar:
        return f"phash{hash_size}"
    return f"phash{hash_size}-mask" + ("" if fraction == STATUS_BAR_FRACTION else f"{fraction:g}")


def status_bar_rows(height: int, fraction: float = STATUS_BAR_FRACTION) -> int:
    return max(0, round(height * fraction))


def mask_status_bar(
    image: Image.Image, rows: int | None = None, fraction: float = STATUS_BAR_FRACTION
) -> Image.Image:
    """A copy of ``image`` with its top ``rows`` (default: the status bar, ``fraction`` of the
    height) painted one colour."""
    rows = status_bar_rows(image.height, fraction) if rows is None else rows
    out = image.convert("RGB")  # always a copy
    if rows > 0:
        ImageDraw.Draw(out).rectangle((0, 0, out.width, min(rows, out.height) - 1), fill=MASK_COLOUR)
    return out


def phash_image(
    image: Image.Image,
    *,
    hash_size: int = DEFAULT_HASH_SIZE,
    mask: bool = False,
    mask_rows: int | None = None,
    mask_fraction: float = STATUS_BAR_FRACTION,
) -> str:
    """Hex pHash of a PIL image; ``mask`` paints the status bar (``mask_fraction`` of the height, or
    the top ``mask_rows`` rows) first."""
    if mask:
        image = mask_status_bar(image, mask_rows, mask_fraction)
    return str(imagehash.phash(image, hash_size=hash_size))


def phash_png(
    data: bytes,
    *,
    hash_size: int = DEFAULT_HASH_SIZE,
    mask: bool = False,
    mask_rows: int | None = None,
    mask_fraction: float = STATUS_BAR_FRACTION,
) -> str:
    """Hex pHash of encoded image bytes (PNG or any format Pillow reads)."""
    try:
        with Image.open(io.BytesIO(data)) as image:
            image.load()
            return phash_image(
                image, hash_size=hash_size, mask=mask, mask_rows=mask_rows, mask_fraction=mask_fraction
            )
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        raise ImageDecodeError(f"cannot hash screenshot ({len(data)} bytes): {exc}") from None


# --- bit forms ------------------------------------------------------------------------------------------


def hex_to_int(value: str, nbits: int) -> int:
    """The hash as a Python int (for the reference loop); rejects strings that do not fit ``nbits``."""
    try:
        number = int(value, 16)
    except (TypeError, ValueError):
        raise ValueError(f"not a hex hash: {value!r}") from None
    if number >> nbits:
        raise ValueError(f"hash {value!r} has more than {nbits} bits")
    return number


def words_per_hash(nbits: int) -> int:
    return (nbits + 63) // 64


def pack_bytes(hexes: Sequence[str], nbits: int) -> np.ndarray:
    """``(n, ceil(nbits / 8))`` uint8, big-endian: byte 0 holds the first (most significant) bits."""
    nbytes = (nbits + 7) // 8
    width = nbytes * 2
    try:
        joined = "".join(hexes)
    except TypeError:
        joined = ""
    if hexes and not (joined and min(map(len, hexes)) == width == max(map(len, hexes))):
        # Not all full width (short strings are zero-padded; a long one is an error).
        for h in hexes:
            if not isinstance(h, str) or len(h) > width:
                raise ValueError(f"hash {h!r} is not a hex string of at most {width} digits")
        joined = "".join(h.rjust(width, "0") for h in hexes)
    try:
        buf = bytes.fromhex(joined)
    except ValueError:
        for h in hexes:
            hex_to_int(h, nbits)
        raise ValueError("hashes are not hex strings") from None
    out = np.frombuffer(buf, dtype=np.uint8).reshape(len(hexes), nbytes)
    rest = nbits % 8
    if rest and len(hexes):
        over = (out[:, 0] >> rest) != 0  # pad bits above the hash's top bit must be zero
        if over.any():
            raise ValueError(f"hash {hexes[int(np.argmax(over))]!r} has more than {nbits} bits")
    return out


def pack_words(hexes: Sequence[str], nbits: int) -> np.ndarray:
    """``(n, ceil(nbits / 64))`` uint64: the hashes as 64-bit words (zero-padded), for XOR + popcount."""
    raw = pack_bytes(hexes, nbits)
    nwords = words_per_hash(nbits)
    padded = np.zeros((raw.shape[0], nwords * 8), dtype=np.uint8)
    padded[:, nwords * 8 - raw.shape[1] :] = raw
    return padded.view(">u8").astype(np.uint64)


def unpack_bits(hexes: Sequence[str], nbits: int) -> np.ndarray:
    """``(n, nbits)`` uint8 of 0/1, first bit first."""
    raw = pack_bytes(hexes, nbits)
    bits = np.unpackbits(raw, axis=1)
    return bits[:, bits.shape[1] - nbits :]


_HAS_BITWISE_COUNT = hasattr(np, "bitwise_count")
_BYTE_POPCOUNT = np.array([bin(i).count("1") for i in range(256)], dtype=np.uint8)


def popcount_table(words: np.ndarray) -> np.ndarray:
    """Set bits per element of a uint64 array through a 256-entry byte table (for NumPy < 2)."""
    as_bytes = np.ascontiguousarray(words, dtype=np.uint64).view(np.uint8).reshape(*np.shape(words), 8)
    return _BYTE_POPCOUNT[as_bytes].sum(axis=-1, dtype=np.uint8)


def popcount(words: np.ndarray) -> np.ndarray:
    """Set bits per element of a uint64 array (NumPy 2's ``bitwise_count``, else a byte table)."""
    if _HAS_BITWISE_COUNT:
        return np.bitwise_count(words)
    return popcount_table(words)


def hamming_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamming distances between rows of packed words (broadcasting over leading axes), uint16.

    Word by word: one XOR + popcount + add per word on whole arrays is much faster than a
    reduction over a short last axis."""
    nwords = a.shape[-1]
    if b.shape[-1] != nwords:
        raise ValueError(f"hashes of {nwords} and {b.shape[-1]} words")
    acc = popcount(np.bitwise_xor(a[..., 0], b[..., 0])).astype(np.uint16)
    for w in range(1, nwords):
        acc += popcount(np.bitwise_xor(a[..., w], b[..., w]))
    return acc


def hamming_hex(a: str, b: str) -> int:
    return (int(a, 16) ^ int(b, 16)).bit_count()


def similarity(distance: int, nbits: int) -> float:
    """The paper's similarity: 1 − hamming / bits."""
    return 1.0 - distance / nbits
