"""Whether bytes are one whole PNG: signature, IHDR first, every chunk inside the data with a matching
CRC, IEND last. Cheap (no decoding: a CRC pass over the bytes), so every screenshot is checked before it
is stored."""

from __future__ import annotations

import zlib

from openmobile_core.errors import ImageDecodeError

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def check_png(data: bytes, what: str = "screenshot") -> tuple[int, int]:
    """The PNG's (width, height); ``ImageDecodeError`` naming the first problem when ``data`` is not a
    whole PNG (truncated, bytes changed, not a PNG at all)."""
    if not isinstance(data, bytes | bytearray | memoryview):
        raise ImageDecodeError(f"{what} is {type(data).__name__}, not PNG bytes")
    view = memoryview(data)
    if len(view) < 8 or bytes(view[:8]) != PNG_SIGNATURE:
        raise ImageDecodeError(f"{what} is not a PNG ({len(view)} bytes starting {bytes(view[:16])!r})")
    pos, first, size = 8, True, (0, 0)
    while True:
        if pos + 12 > len(view):
            raise ImageDecodeError(
                f"{what} is a truncated PNG: it ends at byte {len(view)} inside a chunk header"
            )
        length = int.from_bytes(view[pos : pos + 4], "big")
        kind = bytes(view[pos + 4 : pos + 8])
        end = pos + 8 + length
        if end + 4 > len(view):
            raise ImageDecodeError(
                f"{what} is a truncated PNG: its {kind.decode('latin-1')!r} chunk needs {end + 4} bytes, "
                f"it has {len(view)}"
            )
        crc = int.from_bytes(view[end : end + 4], "big")
        if zlib.crc32(view[pos + 4 : end]) != crc:
            raise ImageDecodeError(
                f"{what} is a corrupt PNG: the CRC of its {kind.decode('latin-1')!r} chunk at byte {pos} does not match"
            )
        if first:
            if kind != b"IHDR" or length != 13:
                raise ImageDecodeError(f"{what} is a corrupt PNG: its first chunk is {kind!r}, not IHDR")
            size = (
                int.from_bytes(view[pos + 8 : pos + 12], "big"),
                int.from_bytes(view[pos + 12 : pos + 16], "big"),
            )
            first = False
        pos = end + 4
        if kind == b"IEND":
            return size
