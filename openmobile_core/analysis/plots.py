"""The analyses' figures as PNG files, drawn with matplotlib's object API (no pyplot state, any thread)."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from pathlib import Path

from matplotlib.figure import Figure


def overlap_histogram(
    edges: Sequence[float], counts: Sequence[int], threshold: float, path: Path, *, title: str = ""
) -> Path:
    """Histogram of nearest-benchmark similarities with the threshold as a dashed line."""
    fig = Figure(figsize=(6.4, 3.6), dpi=100)
    ax = fig.add_subplot()
    widths = [b - a for a, b in itertools.pairwise(edges)]
    ax.bar(edges[:-1], counts, width=widths, align="edge", color="#4C72B0", edgecolor="white")
    ax.axvline(threshold, color="#C44E52", linestyle="--", label=f"threshold {threshold:g}")
    ax.set_xlabel("cosine similarity to the nearest benchmark instruction")
    ax.set_ylabel("synthetic instructions")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format="png")
    return path


def coverage_curves(
    curves: Mapping[str, Sequence[tuple[int, float]]], path: Path, *, title: str = ""
) -> Path:
    """One line per curve (label → (instructions, coverage) points) on the same axes."""
    fig = Figure(figsize=(6.4, 3.8), dpi=100)
    ax = fig.add_subplot()
    for label, points in curves.items():
        if points:
            xs, ys = zip(*points, strict=True)
            ax.plot(xs, [100 * y for y in ys], marker="o", markersize=3, label=label)
    ax.set_xlabel("synthetic instructions")
    ax.set_ylabel("benchmark functionalities covered (%)")
    ax.set_ylim(0, 100)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format="png")
    return path


def bar_chart(values: Mapping[str, float], path: Path, *, xlabel: str, title: str = "") -> Path:
    """Horizontal bars, one per key (statistics per strategy or per app)."""
    fig = Figure(figsize=(6.4, max(2.0, 0.35 * len(values) + 1)), dpi=100)
    ax = fig.add_subplot()
    labels = list(values)
    ax.barh(labels, [values[k] for k in labels], color="#55A868")
    ax.set_xlabel(xlabel)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, format="png")
    return path
