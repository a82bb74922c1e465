"""Shared storage between hosts: files under an fsspec URL (a local path, ``file://``, ``s3://``,
``gs://``… where their fsspec packages are installed) that device hosts write and the store host reads."""

from __future__ import annotations

import posixpath
import uuid
from pathlib import Path

import fsspec
from fsspec.core import split_protocol

from openmobile_core.errors import ConfigError, StoreError

# Protocols that name this machine's file system: writes go through a temp file and a rename there.
_LOCAL = ("file", "local")
# The fsspec package each common object store needs (for the error that says what to install).
_PACKAGES = {"s3": "s3fs", "s3a": "s3fs", "gs": "gcsfs", "gcs": "gcsfs", "az": "adlfs", "abfs": "adlfs"}


class SharedStorage:
    """Put and get files by path relative to a root URL. Errors are ``StoreError``; an I/O error of
    the file system (a network store that did not answer) is transient, a missing file is not."""

    def __init__(self, url: str) -> None:
        if not url or not str(url).strip():
            raise ConfigError(
                "storage.shared_url is empty: give a local path or an fsspec URL (s3://…, gs://…)"
            )
        url = str(url).strip()
        protocol, _ = split_protocol(url)
        protocol = protocol or "file"
        if protocol not in fsspec.available_protocols():
            raise ConfigError(
                f"storage.shared_url {url!r}: unknown protocol {protocol!r} (fsspec knows e.g. file, s3, gs, "
                "memory); give a local path or a URL of an installed fsspec file system"
            )
        try:
            self.fs = fsspec.filesystem(protocol)
        except ImportError as exc:
            package = _PACKAGES.get(protocol, f"the fsspec implementation of {protocol}://")
            raise ConfigError(
                f"storage.shared_url {url!r} needs {package}, which is not installed ({exc})"
            ) from None
        self.url = url
        self.protocol = protocol
        root = self.fs._strip_protocol(url)
        self.root = str(Path(root).resolve()) if protocol in _LOCAL else root.rstrip("/")

    def path(self, rel: str) -> str:
        """The file system path of ``rel`` (slash-separated, relative to the root)."""
        rel = rel.strip("/")
        if any(part in ("", ".", "..") for part in rel.split("/")):
            raise StoreError(f"bad shared-storage path {rel!r}")
        return posixpath.join(self.root, rel)

    def url_of(self, rel: str) -> str:
        """``rel`` as a URL (what logs and records show)."""
        path = self.path(rel)
        return path if self.protocol in _LOCAL else f"{self.protocol}://{path}"

    def put_bytes(self, rel: str, data: bytes) -> None:
        target = self.path(rel)
        try:
            if self.protocol in _LOCAL:
                # temp file + rename: a reader never sees a half-written file (object stores' puts are whole).
                self.fs.makedirs(posixpath.dirname(target), exist_ok=True)
                tmp = f"{target}.tmp-{uuid.uuid4().hex}"
                self.fs.pipe_file(tmp, data)
                self.fs.mv(tmp, target)
            else:
                self.fs.pipe_file(target, data)
        except OSError as exc:
            raise StoreError(f"cannot write {self.url_of(rel)}: {exc}", transient=True) from None

    def put_file(self, local: Path, rel: str) -> None:
        self.put_bytes(rel, Path(local).read_bytes())

    def read_bytes(self, rel: str) -> bytes:
        try:
            return self.fs.cat_file(self.path(rel))
        except FileNotFoundError:
            raise StoreError(f"{self.url_of(rel)} does not exist") from None
        except OSError as exc:
            raise StoreError(f"cannot read {self.url_of(rel)}: {exc}", transient=True) from None

    def get_file(self, rel: str, local: Path) -> Path:
        local = Path(local)
        local.parent.mkdir(parents=True, exist_ok=True)
        local.write_bytes(self.read_bytes(rel))
        return local

    def exists(self, rel: str) -> bool:
        try:
            return bool(self.fs.exists(self.path(rel)))
        except OSError as exc:
            raise StoreError(f"cannot reach {self.url_of(rel)}: {exc}", transient=True) from None

    def glob(self, pattern: str) -> list[str]:
        """Paths relative to the root that match ``pattern`` (fsspec glob), sorted."""
        try:
            found = self.fs.glob(self.path(pattern))
        except OSError as exc:
            raise StoreError(f"cannot list {self.url_of(pattern)}: {exc}", transient=True) from None
        prefix = self.root.rstrip("/") + "/"
        return sorted(str(p)[len(prefix) :] for p in found if str(p).startswith(prefix))

    def remove_tree(self, rel: str) -> None:
        """Remove ``rel`` and everything under it (nothing when it does not exist)."""
        if self.exists(rel):
            try:
                self.fs.rm(self.path(rel), recursive=True)
            except FileNotFoundError:
                pass
            except OSError as exc:
                raise StoreError(f"cannot remove {self.url_of(rel)}: {exc}", transient=True) from None
