"""Screenshots into an export: one file per distinct blob, hard-linked from the blob store when the
file system allows (else copied), named by content so a re-export writes the same paths."""

from __future__ import annotations

import errno
import os
from pathlib import Path

from openmobile_core.errors import BlobNotFoundError
from openmobile_core.store.blobs import BlobStore

_CROSS_DEVICE = {errno.EXDEV, errno.EPERM, errno.EMLINK, errno.ENOTSUP}


class ImageSink:
    """Places blobs under ``root`` (the export dir) at ``<folder>/<sha[:2]>/<sha>.png`` and counts
    them; ``link=False`` always copies (for an export that must not share inodes with the store)."""

    def __init__(self, blobs: BlobStore, root: Path, folder: str = "images", *, link: bool = True) -> None:
        self.blobs = blobs
        self.root = root
        self.folder = folder
        self.link = link
        self.placed: dict[str, str] = {}
        self.files = 0
        self.image_bytes = 0
        self.linked = 0
        self.linked_bytes = 0

    def rel(self, sha: str) -> str:
        """Where blob ``sha``'s image goes, relative to the export dir (nothing is placed)."""
        return f"{self.folder}/{sha[:2]}/{sha}.png"

    def add(self, sha: str) -> str:
        """The path of blob ``sha``'s image relative to the export dir (placing it on first use)."""
        rel = self.placed.get(sha)
        if rel is None:
            rel = self.rel(sha)
            self.place(sha, self.root / rel)
            self.placed[sha] = rel
        return rel

    def place(self, sha: str, target: Path) -> None:
        """Put blob ``sha`` at ``target`` (any name: the official format wants its own)."""
        source = self.blobs.path(sha)
        if not source.is_file():
            raise BlobNotFoundError(f"screenshot blob {sha}.png is missing from {self.blobs.root}")
        target.parent.mkdir(parents=True, exist_ok=True)
        size = source.stat().st_size
        self.files += 1
        self.image_bytes += size
        if self.link:
            try:
                os.link(source, target)
                self.linked += 1
                self.linked_bytes += size
                return
            except OSError as exc:
                if exc.errno not in _CROSS_DEVICE:
                    raise
        # A copy is verified: a blob whose bytes no longer hash to its name fails here, loudly.
        target.write_bytes(self.blobs.get(sha))
