"""The DuckDB store and the content-addressed blob folder; the only home of SQL in the project."""

from openmobile_core.store.blobs import BlobStore
from openmobile_core.store.db import Store

__all__ = ["BlobStore", "Store"]
