"""Functionality coverage of a benchmark by synthetic instructions (paper §5.3, Figure 5 left).

Every benchmark task and every synthetic instruction is decomposed into atomic functionalities by
the ``decomposer`` role. A benchmark functionality is covered when some synthetic instruction's
decomposition holds one at cosine ≥ the threshold. The curve is coverage against the number of
synthetic instructions: each repeat takes a seeded random order and grows a prefix, so every curve
is monotone non-decreasing by construction, and so is their mean.
"""

from __future__ import annotations

import json
import random
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from openmobile_core.analysis.instructions import Instruction
from openmobile_core.analysis.overlap import similarity_matrix
from openmobile_core.analysis.plots import coverage_curves
from openmobile_core.errors import ConfigError
from openmobile_core.llm.client import ModelClient
from openmobile_core.llm.prompts.functionality_decompose import (
    FUNCTIONALITY_DECOMPOSE,
    DecomposeInput,
    Decomposition,
)
from openmobile_core.memory.embed import Embedder

ALL = "all"


@dataclass(frozen=True, slots=True)
class Decomposed:
    """One instruction's decomposition (``error`` set when the decomposer failed on it)."""

    id: str
    text: str
    app: str
    functionalities: tuple[str, ...]
    error: str | None = None


@dataclass(frozen=True, slots=True)
class CoverageResult:
    """``curves``: label (``all``, ``strategy:<s>``, ``app:<kind>``) → (instructions, share covered)
    points; ``final``: the share covered by every synthetic instruction, per label."""

    decomposer: str
    embedding_model: str
    threshold: float
    seed: int
    repeats: int
    benchmark_functionalities: tuple[str, ...]
    covered: tuple[str, ...]
    uncovered: tuple[str, ...]
    curves: dict[str, list[tuple[int, float]]]
    final: dict[str, float]
    benchmark: tuple[Decomposed, ...]
    synthetic_failed: int

    def to_dict(self) -> dict:
        return asdict(self)


def decompose_all(client: ModelClient, items: Sequence[Instruction], *, hint: bool) -> list[Decomposed]:
    """Each item's decomposition; a failed item is kept with its error (and no functionalities)."""
    inputs = [DecomposeInput(i.text, i.app if hint else "") for i in items]
    out = []
    for item, outcome in zip(items, client.map(FUNCTIONALITY_DECOMPOSE, inputs), strict=True):
        if outcome.ok:
            d: Decomposition = outcome.unwrap()
            out.append(Decomposed(item.id, item.text, d.app, d.functionalities))
        else:
            out.append(Decomposed(item.id, item.text, "", (), str(outcome.error)))
    return out


def coverage_matrix(
    embedder: Embedder, benchmark: Sequence[str], synthetic: Sequence[Sequence[str]], threshold: float
) -> np.ndarray:
    """``covers[i, j]``: synthetic instruction i holds a functionality at cosine ≥ ``threshold`` to
    benchmark functionality j."""
    phrases = sorted({p for fs in synthetic for p in fs})
    covers = np.zeros((len(synthetic), len(benchmark)), dtype=bool)
    if not phrases or not benchmark:
        return covers
    hit = similarity_matrix(embedder, phrases, list(benchmark)) >= threshold
    row = {p: k for k, p in enumerate(phrases)}
    for i, fs in enumerate(synthetic):
        for p in fs:
            covers[i] |= hit[row[p]]
    return covers


def sizes(n: int, points: int) -> list[int]:
    """``points`` distinct sizes from 1 to ``n`` (every size when n is small)."""
    if n <= 0:
        return []
    return sorted({max(1, round(n * k / (points - 1))) for k in range(points)} | {n})


def curve(
    covers: np.ndarray, columns: np.ndarray, *, points: int, repeats: int, seed: int
) -> list[tuple[int, float]]:
    """Mean share of ``columns`` covered by the first k rows of seeded random orders, for each k."""
    n, total = covers.shape[0], int(columns.sum())
    if n == 0 or total == 0:
        return []
    ks = sizes(n, points)
    acc = np.zeros(len(ks))
    for r in range(repeats):
        order = list(range(n))
        random.Random(f"{seed}:{r}").shuffle(order)
        running = np.logical_or.accumulate(covers[order][:, columns], axis=0)
        acc += running[[k - 1 for k in ks]].sum(axis=1) / total
    return [(k, round(float(v / repeats), 6)) for k, v in zip(ks, acc, strict=True)]


def coverage(
    synthetic: Sequence[Instruction],
    benchmark: Sequence[Instruction],
    client: ModelClient,
    embedder: Embedder,
    *,
    threshold: float = 0.7,
    points: int = 10,
    repeats: int = 5,
    seed: int = 0,
) -> CoverageResult:
    """Coverage curves overall, per synthesis strategy and per benchmark app kind."""
    if not synthetic or not benchmark:
        raise ConfigError("coverage needs synthetic and benchmark instructions")
    bench = decompose_all(client, benchmark, hint=False)
    syn = decompose_all(client, synthetic, hint=True)
    funcs: dict[str, str] = {}  # functionality → the app kind of the first task naming it
    for d in bench:
        for f in d.functionalities:
            funcs.setdefault(f, d.app)
    if not funcs:
        raise ConfigError("the decomposer gave no functionality for any benchmark task")
    names = list(funcs)
    covers = coverage_matrix(embedder, names, [d.functionalities for d in syn], threshold)
    every = np.ones(len(names), dtype=bool)
    curves = {ALL: curve(covers, every, points=points, repeats=repeats, seed=seed)}
    for strategy in sorted({s.strategy for s in synthetic if s.strategy}):
        rows = np.array([s.strategy == strategy for s in synthetic])
        curves[f"strategy:{strategy}"] = curve(covers[rows], every, points=points, repeats=repeats, seed=seed)
    for kind in sorted(set(funcs.values())):
        columns = np.array([funcs[f] == kind for f in names])
        curves[f"app:{kind}"] = curve(covers, columns, points=points, repeats=repeats, seed=seed)
    hit = covers.any(axis=0)
    return CoverageResult(
        decomposer=client.producer(FUNCTIONALITY_DECOMPOSE).describe(),
        embedding_model=embedder.model_name,
        threshold=threshold,
        seed=seed,
        repeats=repeats,
        benchmark_functionalities=tuple(names),
        covered=tuple(f for f, h in zip(names, hit, strict=True) if h),
        uncovered=tuple(f for f, h in zip(names, hit, strict=True) if not h),
        curves=curves,
        final={label: pts[-1][1] if pts else 0.0 for label, pts in curves.items()},
        benchmark=tuple(bench),
        synthetic_failed=sum(d.error is not None for d in syn),
    )


def write_coverage(result: CoverageResult, out: Path) -> dict[str, Path]:
    """``coverage.json`` and two plots: per strategy (with ``all``) and per benchmark app kind."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "json": out / "coverage.json",
        "plot": out / "coverage.png",
        "apps_plot": out / "coverage_apps.png",
    }
    paths["json"].write_text(
        json.dumps(result.to_dict(), indent=2, ensure_ascii=False) + "\n", encoding="utf-8"
    )
    by_strategy = {k: v for k, v in result.curves.items() if not k.startswith("app:")}
    coverage_curves(
        by_strategy, paths["plot"],
        title=f"functionality coverage by strategy\n(decomposer {result.decomposer}, cosine ≥ {result.threshold:g})",
    )  # fmt: skip
    by_app = {k[4:]: v for k, v in result.curves.items() if k.startswith("app:")}
    coverage_curves(by_app, paths["apps_plot"], title="functionality coverage per benchmark app")
    return paths
