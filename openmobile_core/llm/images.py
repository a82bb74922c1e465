"""Screenshots for model prompts: downscale to a max side, base64 data URLs, the red action box."""

from __future__ import annotations

import base64
import io

from PIL import Image, ImageDraw, UnidentifiedImageError

from openmobile_core.errors import ImageDecodeError
from openmobile_core.ui.element import Bounds

ACTION_BOX_COLOR = (255, 0, 0)


def _open(png: bytes) -> Image.Image:
    try:
        image = Image.open(io.BytesIO(png))
        image.load()
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise ImageDecodeError(f"screenshot is not a readable image ({len(png)} bytes): {exc}") from None
    return image


def _encode(image: Image.Image) -> bytes:
    buf = io.BytesIO()
    image.save(buf, format="PNG", optimize=False)
    return buf.getvalue()


def image_size(png: bytes) -> tuple[int, int]:
    return _open(png).size


def prepare_png(png: bytes, max_side: int, mark: Bounds | None = None) -> bytes:
    """What the model is sent: ``png`` downscaled (aspect kept) so its longer side is at most
    ``max_side``, with ``mark`` (in original pixels) boxed in red *after* scaling, so the outline
    stays a crisp few pixels wide however small the image gets. Unchanged bytes when nothing applies.
    """
    image = _open(png)
    width, height = image.size
    scale = min(1.0, max_side / max(width, height))
    if scale == 1.0 and mark is None:
        return png
    if scale < 1.0:
        size = (max(1, round(width * scale)), max(1, round(height * scale)))
        if image.mode not in ("RGB", "RGBA", "L"):
            image = image.convert("RGBA")
        image = image.resize(size, Image.Resampling.LANCZOS)
    if mark is not None:
        scaled = Bounds(*(round(v * scale) for v in mark.as_tuple()))
        image = _box(image, scaled)
    return _encode(image)


def png_data_url(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _box(image: Image.Image, bounds: Bounds, width: int | None = None) -> Image.Image:
    image = image.convert("RGB")
    w, h = image.size
    # About 0.6% of the shorter side (6 px on a 1080-wide screen), at least 2.
    stroke = width or max(2, round(min(w, h) * 0.006))
    left = min(max(bounds.left, 0), w - 1)
    top = min(max(bounds.top, 0), h - 1)
    right = min(max(bounds.right - 1, left), w - 1)
    bottom = min(max(bounds.bottom - 1, top), h - 1)
    ImageDraw.Draw(image).rectangle((left, top, right, bottom), outline=ACTION_BOX_COLOR, width=stroke)
    return image


def draw_action_box(png: bytes, bounds: Bounds, *, width: int | None = None) -> bytes:
    """The screenshot at full size with ``bounds`` outlined in red, as the paper's annotation prompt shows it."""
    return _encode(_box(_open(png), bounds, width))
