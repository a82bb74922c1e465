"""Overlap of synthetic with benchmark instructions: nearest pairs both ways by normalized cosine, the
histogram, the share above a threshold, mean and quantiles (paper §5.3, Figure 4 left, appendix table)."""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from openmobile_core.analysis.instructions import Instruction
from openmobile_core.analysis.plots import overlap_histogram
from openmobile_core.errors import ConfigError
from openmobile_core.memory.embed import Embedder, normalise

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


@dataclass(frozen=True, slots=True)
class NearestPair:
    """``query`` (one side) and its nearest instruction on the other side with their cosine."""

    query_id: str
    query: str
    nearest_id: str
    nearest: str
    similarity: float


@dataclass(frozen=True, slots=True)
class OverlapResult:
    """``synthetic_nearest[i]`` is synthetic instruction i's nearest benchmark one (the distribution
    the share and the histogram are of); ``benchmark_nearest`` the appendix table's rows."""

    model: str
    threshold: float
    synthetic_count: int
    benchmark_count: int
    share_above: float
    mean: float
    quantiles: dict[str, float]
    histogram_edges: tuple[float, ...]
    histogram_counts: tuple[int, ...]
    synthetic_nearest: tuple[NearestPair, ...]
    benchmark_nearest: tuple[NearestPair, ...]

    def to_dict(self) -> dict:
        return asdict(self)

    def summary(self) -> dict:
        """The headline numbers (no per-instruction rows)."""
        keys = (
            "model",
            "threshold",
            "synthetic_count",
            "benchmark_count",
            "share_above",
            "mean",
            "quantiles",
        )
        return {k: getattr(self, k) for k in keys}


def similarity_matrix(embedder: Embedder, rows: Sequence[str], cols: Sequence[str]) -> np.ndarray:
    """Cosine of every (row, column) pair; vectors are re-normalised so any embedder gives a cosine."""
    a = normalise(embedder.embed(list(rows)))
    b = normalise(embedder.embed(list(cols)))
    return np.clip(a @ b.T, -1.0, 1.0)


def _pairs(
    queries: Sequence[Instruction], others: Sequence[Instruction], sim: np.ndarray
) -> tuple[NearestPair, ...]:
    best = sim.argmax(axis=1)
    return tuple(
        NearestPair(q.id, q.text, others[j].id, others[j].text, round(float(sim[i, j]), 6))
        for i, (q, j) in enumerate(zip(queries, best, strict=True))
    )


def overlap(
    synthetic: Sequence[Instruction],
    benchmark: Sequence[Instruction],
    embedder: Embedder,
    *,
    threshold: float = 0.7,
    bins: int = 20,
) -> OverlapResult:
    """The overlap analysis of ``synthetic`` against ``benchmark`` with ``embedder``."""
    if not synthetic:
        raise ConfigError("overlap needs at least one synthetic instruction")
    if not benchmark:
        raise ConfigError("overlap needs at least one benchmark instruction")
    sim = similarity_matrix(embedder, [s.text for s in synthetic], [b.text for b in benchmark])
    nearest = sim.max(axis=1)
    counts, edges = np.histogram(nearest, bins=bins, range=(min(0.0, float(nearest.min())), 1.0))
    return OverlapResult(
        model=embedder.model_name,
        threshold=threshold,
        synthetic_count=len(synthetic),
        benchmark_count=len(benchmark),
        share_above=round(float((nearest > threshold).mean()), 6),
        mean=round(float(nearest.mean()), 6),
        quantiles={f"q{round(q * 100):02d}": round(float(np.quantile(nearest, q)), 6) for q in QUANTILES},
        histogram_edges=tuple(round(float(e), 6) for e in edges),
        histogram_counts=tuple(int(c) for c in counts),
        synthetic_nearest=_pairs(synthetic, benchmark, sim),
        benchmark_nearest=_pairs(benchmark, synthetic, sim.T),
    )


def _write_pairs(path: Path, pairs: Sequence[NearestPair], query: str, nearest: str) -> None:
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow([f"{query}_id", query, f"{nearest}_id", f"nearest_{nearest}", "similarity"])
        for p in sorted(pairs, key=lambda p: -p.similarity):
            writer.writerow([p.query_id, p.query, p.nearest_id, p.nearest, f"{p.similarity:.6f}"])


def write_overlap(result: OverlapResult, out: Path) -> dict[str, Path]:
    """``overlap.json`` (everything), two CSVs of nearest pairs (sorted by similarity) and the
    histogram plot ``overlap.png``; returns the paths by kind."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "json": out / "overlap.json",
        "benchmark_csv": out / "overlap_benchmark_nearest.csv",
        "synthetic_csv": out / "overlap_synthetic_nearest.csv",
        "plot": out / "overlap.png",
    }
    paths["json"].write_text(
        json.dumps(result.to_dict(), indent=2, ensure_ascii=False) + "\n", encoding="utf-8"
    )
    _write_pairs(paths["benchmark_csv"], result.benchmark_nearest, "benchmark", "synthetic")
    _write_pairs(paths["synthetic_csv"], result.synthetic_nearest, "synthetic", "benchmark")
    overlap_histogram(
        result.histogram_edges,
        result.histogram_counts,
        result.threshold,
        paths["plot"],
        title=f"nearest-benchmark similarity of {result.synthetic_count} instructions "
        f"({result.share_above:.1%} > {result.threshold:g})",
    )
    return paths
