"""Each analysis as one call from inputs to files: what the CLI and the Prefect tasks both run."""

from __future__ import annotations

from pathlib import Path

from openmobile_core.analysis.coverage import CoverageResult, coverage, write_coverage
from openmobile_core.analysis.instructions import (
    Instruction,
    default_benchmark_path,
    read_instructions,
    run_instructions,
)
from openmobile_core.analysis.overlap import OverlapResult, overlap, write_overlap
from openmobile_core.analysis.removal import Subset, write_subsets
from openmobile_core.analysis.stats import DatasetStats, dataset_stats, write_stats
from openmobile_core.config import AnalysisConfig
from openmobile_core.errors import ConfigError
from openmobile_core.llm.client import ModelClient
from openmobile_core.memory.embed import Embedder
from openmobile_core.store import Store


def benchmark_instructions(cfg: AnalysisConfig, path: Path | str | None = None) -> list[Instruction]:
    """``path``, else ``analysis.benchmark``, else the packaged AndroidWorld test instructions."""
    return read_instructions(path or cfg.benchmark or default_benchmark_path())


def synthetic_instructions(
    store: Store | None, run_id: str | None, path: Path | str | None
) -> list[Instruction]:
    """A file's instructions when given, else the run's accepted tasks."""
    if path is not None:
        return read_instructions(path)
    if store is None or run_id is None:
        raise ConfigError("give a run or an instruction file")
    return run_instructions(store, run_id)


def overlap_job(
    synthetic: list[Instruction], benchmark: list[Instruction], embedder: Embedder, cfg: AnalysisConfig,
    out: Path, *, threshold: float | None = None,
) -> tuple[OverlapResult, dict[str, Path]]:  # fmt: skip
    result = overlap(
        synthetic, benchmark, embedder,
        threshold=cfg.overlap_threshold if threshold is None else threshold, bins=cfg.histogram_bins,
    )  # fmt: skip
    return result, write_overlap(result, out)


def coverage_job(
    synthetic: list[Instruction], benchmark: list[Instruction], client: ModelClient, embedder: Embedder,
    cfg: AnalysisConfig, out: Path, *, seed: int,
) -> tuple[CoverageResult, dict[str, Path]]:  # fmt: skip
    result = coverage(
        synthetic, benchmark, client, embedder, threshold=cfg.coverage_threshold,
        points=cfg.coverage_points, repeats=cfg.coverage_repeats, seed=seed,
    )  # fmt: skip
    return result, write_coverage(result, out)


def stats_job(store: Store, run_id: str, out: Path) -> tuple[DatasetStats, dict[str, Path]]:
    result = dataset_stats(store, run_id)
    return result, write_stats(result, out)


def removal_job(
    export: Path, benchmark: list[Instruction], embedder: Embedder, cfg: AnalysisConfig, out: Path, *,
    seed: int, dataset_name: str,
) -> list[Subset]:  # fmt: skip
    return write_subsets(
        export, out, benchmark, embedder, percents=cfg.removal_percents, seed=seed, dataset_name=dataset_name
    )
