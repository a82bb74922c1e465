"""Content-addressed blobs at ``<root>/<2 hex>/<sha256>.<ext>``: written atomically, verified on every read
and before every placement, failures typed (``BlobWriteError``, ``BlobCorruptError``, ``BlobNotFoundError``)."""

from __future__ import annotations

import errno
import hashlib
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from openmobile_core.errors import BlobCorruptError, BlobNotFoundError, BlobWriteError, StoreError

# A hard link fails with these when the target is on another file system (or links are not allowed):
# the blob is copied instead.
_CROSS_DEVICE = {errno.EXDEV, errno.EPERM, errno.EMLINK, errno.ENOTSUP}
_HEX = frozenset("0123456789abcdef")


@dataclass(frozen=True, slots=True)
class BadBlob:
    """A blob file that is not what its name says (``openmobile store verify`` lists them)."""

    path: Path
    problem: str


class BlobStore:
    """The blob folder of one data dir. Every byte written goes through ``_write`` and every placement
    through ``_link``: the two hooks a fault-injecting subclass overrides (a full disk in the tests)."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def path(self, sha: str, ext: str = "png") -> Path:
        if len(sha) != 64 or not set(sha) <= _HEX:
            raise StoreError(f"not a sha256 blob name: {sha!r}")
        return self.root / sha[:2] / f"{sha}.{ext}"

    # writing -------------------------------------------------------------------------------------
    def put(self, data: bytes, ext: str = "png") -> str:
        """Store ``data`` and return its sha256. An existing blob is kept only when its bytes are
        ``data``'s (one read and a byte comparison: exact, and no dearer than hashing); a corrupt or
        truncated one is replaced. A failed write (``BlobWriteError``) leaves no file behind."""
        sha = hashlib.sha256(data).hexdigest()
        target = self.path(sha, ext)
        if self._holds(target, data):
            return sha
        self._write_atomic(target, data, f"blob {sha}.{ext}")
        return sha

    def _write_atomic(self, target: Path, data: bytes, what: str) -> None:
        """``data`` at ``target`` whole or not at all: a temp file in the same folder, then a rename."""
        tmp: str | None = None
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=target.parent)
            with os.fdopen(fd, "wb") as fh:
                self._write(fh, data)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        except OSError as exc:
            raise BlobWriteError(f"cannot write {what} to {target.parent}: {_reason(exc)}") from None
        finally:
            if tmp is not None and os.path.exists(tmp):
                Path(tmp).unlink(missing_ok=True)

    def _write(self, fh: BinaryIO, data: bytes) -> None:
        """Write ``data`` to the open temp file (the hook for simulated write failures)."""
        fh.write(data)

    def _link(self, source: Path, target: Path) -> None:
        """Hard-link ``source`` at ``target`` (the hook for simulated placement failures)."""
        os.link(source, target)

    @staticmethod
    def _holds(target: Path, data: bytes) -> bool:
        try:
            if target.stat().st_size != len(data):
                return False
            return target.read_bytes() == data
        except FileNotFoundError:
            return False

    # reading -------------------------------------------------------------------------------------
    def get(self, sha: str, ext: str = "png") -> bytes:
        """The blob's bytes; ``BlobNotFoundError`` when absent, ``BlobCorruptError`` when they no longer
        hash to its name (changed on disk): a bad blob is never returned."""
        target = self.path(sha, ext)
        try:
            data = target.read_bytes()
        except FileNotFoundError:
            raise BlobNotFoundError(f"blob {sha}.{ext} is missing from {self.root}") from None
        if hashlib.sha256(data).hexdigest() != sha:
            raise BlobCorruptError(
                f"blob {target} is corrupt: its bytes do not hash to its name (changed on disk); "
                "`openmobile store verify` lists every bad blob, re-exploring its app rewrites it"
            )
        return data

    def exists(self, sha: str, ext: str = "png") -> bool:
        return self.path(sha, ext).is_file()

    def place(self, sha: str, target: Path, ext: str = "png", *, link: bool = True) -> tuple[int, bool]:
        """Put blob ``sha`` at ``target`` (an export's image), verified first: a hard link when ``link``
        and the file system allow, else an atomic copy. Returns (bytes, whether it was linked)."""
        data = self.get(sha, ext)  # verifies: a corrupt blob is never linked into an export
        if link:
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
                self._link(self.path(sha, ext), target)
                return len(data), True
            except OSError as exc:
                if exc.errno not in _CROSS_DEVICE:
                    raise BlobWriteError(
                        f"cannot place blob {sha}.{ext} at {target}: {_reason(exc)}"
                    ) from None
        self._write_atomic(target, data, f"blob {sha}.{ext}")
        return len(data), False

    def verify(self) -> Iterator[BadBlob]:
        """Every blob file whose bytes do not hash to its name, or whose name is not a blob's."""
        if not self.root.is_dir():
            return
        for path in sorted(self.root.rglob("*")):
            if not path.is_file():
                continue
            sha = path.name.split(".", 1)[0]
            if path.name.startswith(".tmp-"):
                yield BadBlob(path, "left-over temporary file of an interrupted write")
            elif len(sha) != 64 or not set(sha) <= _HEX or path.parent.name != sha[:2]:
                yield BadBlob(path, "not a blob name")
            elif hashlib.sha256(path.read_bytes()).hexdigest() != sha:
                yield BadBlob(path, "corrupt: its bytes do not hash to its name")


def _reason(exc: OSError) -> str:
    """``[Errno 28] No space left on device (ENOSPC)``: the OS message with the errno's name."""
    name = errno.errorcode.get(exc.errno or 0, "")
    return f"{exc.strerror or exc}" + (f" ({name})" if name else "")
