"""Content-addressed blobs at ``<root>/<2 hex>/<sha256>.<ext>``, written atomically, verified on read."""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from openmobile_core.errors import BlobCorruptError, BlobNotFoundError, StoreError


class BlobStore:
    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def path(self, sha: str, ext: str = "png") -> Path:
        if len(sha) != 64 or any(c not in "0123456789abcdef" for c in sha):
            raise StoreError(f"not a sha256 blob name: {sha!r}")
        return self.root / sha[:2] / f"{sha}.{ext}"

    def put(self, data: bytes, ext: str = "png") -> str:
        """Store ``data`` and return its sha256. An existing blob is kept only when its bytes are
        ``data``'s (one read and a byte comparison: exact, and no dearer than hashing); a corrupt or truncated
        one is replaced."""
        sha = hashlib.sha256(data).hexdigest()
        target = self.path(sha, ext)
        if self._holds(target, data):
            return sha
        target.parent.mkdir(parents=True, exist_ok=True)
        # temp file in the same folder + rename: readers never see a half-written blob.
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=target.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return sha

    @staticmethod
    def _holds(target: Path, data: bytes) -> bool:
        try:
            if target.stat().st_size != len(data):
                return False
            return target.read_bytes() == data
        except FileNotFoundError:
            return False

    def get(self, sha: str, ext: str = "png") -> bytes:
        target = self.path(sha, ext)
        try:
            data = target.read_bytes()
        except FileNotFoundError:
            raise BlobNotFoundError(f"blob {sha}.{ext} is missing from {self.root}") from None
        if hashlib.sha256(data).hexdigest() != sha:
            raise BlobCorruptError(f"blob {target} is corrupt: its bytes do not hash to its name")
        return data

    def exists(self, sha: str, ext: str = "png") -> bool:
        return self.path(sha, ext).is_file()
