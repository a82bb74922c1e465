"""Screenshots into an export: one file per distinct blob, hard-linked from the blob store when the
file system allows (else copied), named by content so a re-export writes the same paths."""

from __future__ import annotations

from pathlib import Path

from openmobile_core.store.blobs import BlobStore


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
        """Put blob ``sha`` at ``target`` (any name: the official format wants its own), verified first:
        a blob whose bytes were changed on disk fails here (``BlobCorruptError``), never exported."""
        size, linked = self.blobs.place(sha, target, link=self.link)
        self.files += 1
        self.image_bytes += size
        if linked:
            self.linked += 1
            self.linked_bytes += size
