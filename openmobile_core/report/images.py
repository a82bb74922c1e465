"""The report's pictures: thumbnails of screenshots, and step screenshots with the action drawn on them.

Every picture is written once under the site's ``img/`` (named by the content it shows) and linked
by a path relative to the page, so the site opens from disk anywhere it is copied.
"""

from __future__ import annotations

import hashlib
import io
import logging
from pathlib import Path

from PIL import Image, ImageDraw

from openmobile_core.errors import OpenMobileError
from openmobile_core.store.blobs import BlobStore
from openmobile_core.ui.actions import GRID_MAX, Action

log = logging.getLogger(__name__)

THUMB_WIDTH = 216
STEP_WIDTH = 320
MARKER = (230, 40, 40)


class ImageSink:
    """Writes pictures under ``root/img`` once each; counts what it wrote."""

    def __init__(self, root: Path, blobs: BlobStore) -> None:
        self.root = root
        self.blobs = blobs
        self.dir = root / "img"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.written = 0
        self.missing = 0
        self.bad: dict[str, str] = {}  # blob sha → why it was left out (named in report.json and the log)

    def _open(self, sha: str) -> Image.Image | None:
        try:
            return Image.open(io.BytesIO(self.blobs.get(sha))).convert("RGB")
        except (OpenMobileError, OSError, ValueError) as exc:  # a missing or corrupt blob: the page says so
            self.missing += 1
            if sha not in self.bad:
                self.bad[sha] = f"{type(exc).__name__}: {exc}"
                log.warning("report: screenshot %s left out: %s", sha, self.bad[sha])
            return None

    def _save(self, name: str, make) -> str | None:
        path = self.dir / name
        if not path.exists():
            image = make()
            if image is None:
                return None
            image.save(path, format="JPEG", quality=80)
            self.written += 1
        return f"img/{name}"

    def thumbnail(self, sha: str, width: int = THUMB_WIDTH) -> str | None:
        """Site-relative path of ``sha``'s thumbnail (None when the blob is missing or unreadable)."""

        def make() -> Image.Image | None:
            image = self._open(sha)
            return None if image is None else _scaled(image, width)

        return self._save(f"t{width}-{sha[:24]}.jpg", make)

    def step(self, sha: str, action: Action, width: int = STEP_WIDTH) -> str | None:
        """Site-relative path of the step screenshot ``sha`` with ``action`` marked on it."""
        key = hashlib.sha256(f"{sha}|{action!r}".encode()).hexdigest()[:24]

        def make() -> Image.Image | None:
            image = self._open(sha)
            return None if image is None else mark(_scaled(image, width), action)

        return self._save(f"s{width}-{key}.jpg", make)


def _scaled(image: Image.Image, width: int) -> Image.Image:
    height = max(1, round(image.height * width / image.width))
    return image.resize((width, height), Image.Resampling.LANCZOS)


def _pixel(point: tuple[int, int], size: tuple[int, int]) -> tuple[float, float]:
    # The one divisor of ui/actions.py, applied to the thumbnail's own size.
    return (point[0] / GRID_MAX * (size[0] - 1), point[1] / GRID_MAX * (size[1] - 1))


def mark(image: Image.Image, action: Action) -> Image.Image:
    """``image`` with ``action`` drawn: a ring at a tap, a ring and an arrow for a swipe, a caption
    for actions without a point (type, system button, wait, answer, terminate)."""
    draw = ImageDraw.Draw(image)
    r = max(6, image.width // 22)
    if action.coordinate is not None:
        x, y = _pixel(action.coordinate, image.size)
        draw.ellipse((x - r, y - r, x + r, y + r), outline=MARKER, width=3)
        draw.ellipse((x - 2, y - 2, x + 2, y + 2), fill=MARKER)
        if action.coordinate2 is not None:
            x2, y2 = _pixel(action.coordinate2, image.size)
            draw.line((x, y, x2, y2), fill=MARKER, width=3)
            draw.ellipse((x2 - 4, y2 - 4, x2 + 4, y2 + 4), fill=MARKER)
    if action.coordinate is None or action.type in ("type", "long_press"):
        caption = action.type + (f": {action.text}" if action.text else "") + (
            f" {action.button}" if action.button else ""
        ) + (f" ({action.status})" if action.status else "")  # fmt: skip
        box = (0, image.height - 22, image.width, image.height)
        draw.rectangle(box, fill=(20, 20, 20))
        draw.text((4, image.height - 18), caption[:48], fill=(255, 255, 255))
    return image
