"""Removal subsets (paper §5.3, Figure 4 right): an export's LLaMA-Factory dataset with the k% most
benchmark-similar instructions removed, and seeded random removals of the same sizes.

The input is any LLaMA-Factory sharegpt export (``dataset_info.json`` + its sample files, images
relative to it); a sample's instruction is read from its first user turn (``The user query: …``).
Removal is by instruction: every sample (step) of a removed instruction goes. Output is one dataset
directory with a ``dataset_info.json`` naming every subset, its images hard-linked (or copied) so
the paths stay relative.
"""

from __future__ import annotations

import json
import math
import os
import random
import re
import shutil
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from openmobile_core.analysis.instructions import Instruction
from openmobile_core.analysis.overlap import similarity_matrix
from openmobile_core.errors import ConfigError
from openmobile_core.memory.embed import Embedder

_QUERY = re.compile(r"The user query:\s*(.+)")
MANIFEST = "subsets.json"
_IMAGE_TAG = "<image>"


@dataclass(frozen=True, slots=True)
class Subset:
    """One dataset: ``removed`` instructions (by text) and the samples that remain."""

    name: str
    kind: str  # "full" | "similar" | "random"
    percent: int
    removed: tuple[str, ...]
    instructions: int
    samples: int
    file_name: str


def read_export(root: Path) -> list[dict[str, Any]]:
    """Every sample of every sharegpt file ``dataset_info.json`` lists (train and test splits alike)."""
    info_path = root / "dataset_info.json"
    try:
        info = json.loads(info_path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{root}: no dataset_info.json (is this a LLaMA-Factory export?)") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{info_path}: not JSON: {exc.msg}") from None
    samples: list[dict[str, Any]] = []
    for name, entry in sorted(info.items()):
        if entry.get("formatting") != "sharegpt":
            continue
        path = root / entry["file_name"]
        try:
            text = path.read_text(encoding="utf-8")
            rows = (
                json.loads(text)
                if text.lstrip().startswith("[")
                else [json.loads(x) for x in text.splitlines() if x.strip()]
            )
        except (OSError, json.JSONDecodeError) as exc:
            raise ConfigError(f"{path} (dataset {name}): cannot read samples: {exc}") from None
        samples.extend(rows)
    if not samples:
        raise ConfigError(f"{root}: the export holds no sharegpt samples")
    return samples


def sample_instruction(sample: dict[str, Any]) -> str:
    for message in sample.get("messages", ()):
        if message.get("role") == "user":
            m = _QUERY.search(message.get("content", ""))
            if m:
                # The first step's turn ends in the screenshot's tag on the query's own line.
                return " ".join(m.group(1).replace(_IMAGE_TAG, " ").split())
    raise ConfigError(f"sample {sample.get('id', '?')}: no 'The user query: …' line in its user turn")


def most_similar_first(
    instructions: Sequence[str], benchmark: Sequence[Instruction], embedder: Embedder
) -> list[tuple[str, float]]:
    """Instructions with their nearest-benchmark cosine, most similar first (ties by text)."""
    sim = similarity_matrix(embedder, list(instructions), [b.text for b in benchmark]).max(axis=1)
    return sorted(zip(instructions, (float(s) for s in sim), strict=True), key=lambda p: (-p[1], p[0]))


def removal_count(n: int, percent: int) -> int:
    """Instructions removed for ``percent`` of ``n``: rounded half up, so sizes are exact and stated."""
    return math.floor(n * percent / 100 + 0.5)


def plan_subsets(
    ranked: Sequence[tuple[str, float]], percents: Sequence[int], seed: int
) -> dict[str, tuple[str, int, set[str]]]:
    """name → (kind, percent, removed instruction texts) for the full set, each top-k% and each
    random k% (the random ones from ``random.Random(f"{seed}:{percent}")``)."""
    texts = [t for t, _ in ranked]
    plans: dict[str, tuple[str, int, set[str]]] = {"full": ("full", 0, set())}
    for p in percents:
        k = removal_count(len(texts), p)
        plans[f"minus_similar_{p}"] = ("similar", p, set(texts[:k]))
        plans[f"minus_random_{p}"] = ("random", p, set(random.Random(f"{seed}:{p}").sample(sorted(texts), k)))
    return plans


def _link(src: Path, dst: Path) -> None:
    if dst.exists():
        return
    dst.parent.mkdir(parents=True, exist_ok=True)
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def write_subsets(
    export: Path,
    out: Path,
    benchmark: Sequence[Instruction],
    embedder: Embedder,
    *,
    percents: Sequence[int] = (10, 20, 40),
    seed: int = 0,
    dataset_name: str = "openmobile",
) -> list[Subset]:
    """Write every subset of ``export`` under ``out`` (which must not be ``export``) and return them."""
    if out.resolve() == export.resolve():
        raise ConfigError("write the removal subsets to another directory than the export")
    samples = read_export(export)
    by_text: dict[str, list[dict[str, Any]]] = {}
    for s in samples:
        by_text.setdefault(sample_instruction(s), []).append(s)
    ranked = most_similar_first(list(by_text), benchmark, embedder)
    out.mkdir(parents=True, exist_ok=True)
    info: dict[str, Any] = {}
    subsets = []
    for name, (kind, percent, removed) in plan_subsets(ranked, percents, seed).items():
        kept = [s for text, rows in by_text.items() if text not in removed for s in rows]
        file_name = f"{dataset_name}_{name}.json"
        for s in kept:
            for image in s.get("images", ()):
                _link(export / image, out / image)
        (out / file_name).write_text(
            "[\n" + ",\n".join(json.dumps(s, ensure_ascii=False, sort_keys=True) for s in kept) + "\n]\n",
            encoding="utf-8",
        )
        info[f"{dataset_name}_{name}"] = {
            "file_name": file_name,
            "formatting": "sharegpt",
            "columns": {"messages": "messages", "images": "images"},
            "tags": {"role_tag": "role", "content_tag": "content", "user_tag": "user",
                     "assistant_tag": "assistant", "system_tag": "system"},
        }  # fmt: skip
        subsets.append(
            Subset(
                name, kind, percent, tuple(sorted(removed)), len(by_text) - len(removed), len(kept), file_name
            )
        )
    (out / "dataset_info.json").write_text(json.dumps(info, indent=2) + "\n", encoding="utf-8")
    manifest = {
        "export": str(export),
        "seed": seed,
        "embedding_model": embedder.model_name,
        "similarity": {t: round(s, 6) for t, s in ranked},
        "subsets": [asdict(s) for s in subsets],
    }
    (out / MANIFEST).write_text(json.dumps(manifest, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return subsets
