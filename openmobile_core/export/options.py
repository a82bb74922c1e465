"""What an export is asked for (``ExportOptions``) and what it produced (``ExportSummary``)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Literal

from openmobile_core.config import ExportConfig

ExportFormat = Literal["llamafactory", "jsonl", "parquet", "official"]
FORMATS: tuple[str, ...] = ("llamafactory", "jsonl", "parquet", "official")
ModelFormat = Literal["qwen3vl", "qwen25vl"]
MinSuccess = Literal["configured", "verified", "judge", "claimed", "any"]


@dataclass(frozen=True, slots=True)
class ExportOptions:
    """One export of a run into ``out``; every field but ``out`` and ``overwrite`` is written into the
    export's manifest, so two exports with the same options and data are byte-identical."""

    out: Path
    format: ExportFormat = "llamafactory"
    model_format: ModelFormat = "qwen3vl"
    dataset_name: str = "openmobile"
    strategies: tuple[str, ...] = ()  # empty: every strategy
    apps: tuple[str, ...] = ()  # empty: every app
    min_success: MinSuccess = "configured"
    sample_policies: tuple[str, ...] = ("expert",)
    rewrite_reasoning: bool = True
    history_images: int = 0
    validation_fraction: float = 0.1
    split_by: Literal["trajectory", "app"] = "trajectory"
    split_seed: int = 0
    json_lines: bool = False
    embed_images: bool = False
    overwrite: bool = False

    @classmethod
    def from_config(cls, config: ExportConfig, out: Path, **overrides: Any) -> ExportOptions:
        """The configured defaults with ``overrides`` (None values are ignored) applied."""
        names = {f.name for f in fields(cls)}
        base = {k: v for k, v in config.model_dump().items() if k in names}
        base.update({k: v for k, v in overrides.items() if v is not None})
        for key in ("strategies", "apps", "sample_policies"):
            base[key] = tuple(base.get(key) or ())
        if not base.get("sample_policies"):
            base["sample_policies"] = ("expert",)
        return cls(out=Path(out), **base)

    def manifest(self) -> dict[str, Any]:
        """The options that define the export's content (not where it went, nor how it was replaced)."""
        out = asdict(self)
        for key in ("out", "overwrite"):
            out.pop(key)
        for key in ("strategies", "apps", "sample_policies"):
            out[key] = list(out[key])
        return out


@dataclass(frozen=True, slots=True)
class ExportSummary:
    """Counts of one export. ``dropped`` maps a reason to trajectories (``trajectory:…``) or steps
    (``step:…``) left out; ``image_bytes`` is the size of the distinct images, ``bytes_written`` what
    the export added on disk (hard-linked images add nothing)."""

    run_id: str
    format: str
    out: str
    trajectories: int
    steps: int
    samples: int
    images: int
    image_bytes: int
    bytes_written: int
    linked_images: int
    splits: dict[str, int] = field(default_factory=dict)
    dropped: dict[str, int] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def line(self) -> str:
        dropped = ", ".join(f"{k} {v}" for k, v in sorted(self.dropped.items())) or "none"
        return (
            f"exported run {self.run_id} as {self.format} to {self.out}: {self.samples} samples from "
            f"{self.trajectories} trajectories ({self.steps} steps), {self.images} images "
            f"({self.image_bytes:,} bytes, {self.linked_images} hard-linked), {self.bytes_written:,} bytes "
            f"written; dropped: {dropped}"
        )
