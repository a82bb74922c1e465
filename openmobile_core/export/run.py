"""``export_run``: one run's trajectories into a dataset folder, written whole or not at all.

Everything is written into a temporary folder beside ``out`` and renamed into place at the end, so a
failed export never leaves half a dataset; an existing non-empty ``out`` is refused unless
``overwrite`` (and even then only when it is an earlier export, recognised by its ``export.json``).
The same run and options give byte-identical files: stable order, sorted keys, content-addressed
image names, no timestamps.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from openmobile_core.errors import ExportError
from openmobile_core.export.card import dataset_card
from openmobile_core.export.images import ImageSink
from openmobile_core.export.jsonl import FILE as JSONL_FILE
from openmobile_core.export.jsonl import jsonl_line
from openmobile_core.export.official import ROLLOUTS, TRAIN_FILE, converter_samples, write_rollout
from openmobile_core.export.options import ExportOptions, ExportSummary
from openmobile_core.export.parquet import ParquetWriter
from openmobile_core.export.select import Selected, select
from openmobile_core.export.sharegpt import build_sample, dataset_info, image_tags
from openmobile_core.export.splits import SPLITS, assign
from openmobile_core.store.db import Store
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo

MANIFEST = "export.json"
CARD = "README.md"
Progress = Callable[[int, int], None]


@dataclass
class _Work:
    """What one export run hands its format writer, and what the writer reports back."""

    store: Store
    options: ExportOptions
    root: Path
    selected: list[Selected]
    splits: dict[str, str]
    sink: ImageSink
    dropped: Counter[str]
    files: list[str] = field(default_factory=list)
    samples: int = 0
    usage: str = ""


def _write_json(path: Path, data: Any) -> None:
    path.write_text(json.dumps(data, ensure_ascii=False, indent=2, sort_keys=True) + "\n", encoding="utf-8")


def _write_samples(path: Path, samples: list[dict[str, Any]], json_lines: bool) -> None:
    lines = [json.dumps(s, ensure_ascii=False, sort_keys=True) for s in samples]
    text = "\n".join(lines) + "\n" if json_lines else "[\n" + ",\n".join(lines) + "\n]\n"
    path.write_text(text, encoding="utf-8")


def _llamafactory(w: _Work) -> None:
    o = w.options
    per_split: dict[str, list[dict[str, Any]]] = {split: [] for split in SPLITS}
    for sel in w.selected:
        for i in sel.samples:
            shas = [s.screenshot_sha for s in sel.steps[max(0, i - o.history_images) : i + 1]]
            images = [w.sink.rel(sha) for sha in shas]
            sample = build_sample(
                sel, i, images, model_format=o.model_format, use_rewritten=o.rewrite_reasoning
            )
            # LLaMA-Factory fails a whole batch when the tags and images disagree: check each sample
            # here (a literal "<image>" in an instruction or thought would break it).
            if image_tags(sample["messages"]) != len(images):
                w.dropped["step:image_tag_in_text"] += 1
                continue
            for sha in shas:  # placed only for samples that are written
                w.sink.add(sha)
            per_split[w.splits[sel.trajectory.id]].append(sample)
    ext = "jsonl" if o.json_lines else "json"
    files = {}
    for split, samples in per_split.items():
        if samples:
            files[split] = f"{o.dataset_name}_{split}.{ext}"
            _write_samples(w.root / files[split], samples, o.json_lines)
            w.samples += len(samples)
    _write_json(w.root / "dataset_info.json", dataset_info(o.dataset_name, files))
    w.files += ["dataset_info.json", *files.values(), "images/"]
    template = (
        "qwen3_vl_nothink (Instruct) or qwen3_vl (Thinking)" if o.model_format == "qwen3vl" else "qwen2_vl"
    )
    w.usage = (
        f"LLaMA-Factory: `dataset_dir: <this folder>`, `dataset: {','.join(f'{o.dataset_name}_{s}' for s in files)}`, "
        f"`template: {template}` (see docs/export.md of openmobile-factory for the full command)."
    )


def _jsonl(w: _Work) -> None:
    tasks = TaskRepo(w.store)
    with open(w.root / JSONL_FILE, "w", encoding="utf-8") as fh:
        for sel in w.selected:
            task = tasks.task(sel.trajectory.task_id)
            goal = task.goal.to_dict() if task is not None else None
            fh.write(jsonl_line(sel, w.sink, w.splits[sel.trajectory.id], goal))
            w.samples += len(sel.samples)
    w.files += [JSONL_FILE, "images/"]
    w.usage = "One JSON object per trajectory line; `openmobile_core.export.jsonl.read_jsonl` reads it back."


def _parquet(w: _Work) -> None:
    writer = ParquetWriter(
        w.sink, w.store.blobs, embed_images=w.options.embed_images, use_rewritten=w.options.rewrite_reasoning
    )
    for sel in w.selected:
        writer.add(sel, w.splits[sel.trajectory.id])
        w.samples += len(sel.samples)
    w.files += [*writer.write(w.root), "images/"]
    w.usage = (
        '`datasets.load_dataset("parquet", data_files="steps.parquet", split="train")` (and the same for '
        "`trajectories.parquet`: the two files have different columns); image paths are relative to this folder."
    )


def _official(w: _Work) -> None:
    o = w.options
    samples = []
    for sel in w.selected:
        images = write_rollout(sel, w.root, w.sink)
        samples += converter_samples(sel, images, o.model_format, o.rewrite_reasoning)
    w.samples = len(samples)
    _write_samples(w.root / TRAIN_FILE, samples, json_lines=False)
    _write_json(w.root / "dataset_info.json", dataset_info(o.dataset_name, {"official": TRAIN_FILE}))
    w.files += [f"{ROLLOUTS}/", TRAIN_FILE, "dataset_info.json"]
    w.usage = (
        f"`{ROLLOUTS}/` holds the official code's rollout folders (result.json, screenshot_step{{k}}.png, "
        f"metadata.json); `{TRAIN_FILE}` is its converter's output, `{o.dataset_name}_official` in dataset_info.json."
    )


_WRITERS: dict[str, Callable[[_Work], None]] = {
    "llamafactory": _llamafactory,
    "jsonl": _jsonl,
    "parquet": _parquet,
    "official": _official,
}


def check_target(out: Path, overwrite: bool) -> None:
    """``ExportError`` unless ``out`` is absent, empty, or (with ``overwrite``) an earlier export."""
    if not out.exists():
        return
    if not out.is_dir():
        raise ExportError(f"--out {out} is a file, not a folder")
    if not any(out.iterdir()):
        return
    if not overwrite:
        raise ExportError(f"--out {out} exists and is not empty; pass --overwrite to replace it")
    if not (out / MANIFEST).is_file():
        raise ExportError(
            f"refusing to overwrite {out}: it holds no {MANIFEST}, so it is not an earlier export"
        )


def sweep_stale(out: Path) -> None:
    """Remove what a killed export of ``out`` left beside it: its temporary folder (a half-written
    dataset) and the earlier export it had moved aside. Each name carries the pid of the process that
    made it (``.<out>.tmp-<pid>-…``, ``.<out>.old-.<out>.tmp-<pid>-…``); only a dead process's go, so a
    live export into the same place is left alone."""
    for path in out.parent.glob(f".{out.name}.*-*"):
        match = re.match(rf"\.{re.escape(out.name)}\.(?:old-\.{re.escape(out.name)}\.)?tmp-(\d+)-", path.name)
        if match and path.is_dir() and not _alive(int(match.group(1))):
            shutil.rmtree(path, ignore_errors=True)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def _publish(tmp: Path, out: Path) -> None:
    if out.exists() and not any(out.iterdir()):
        out.rmdir()
    if not out.exists():
        tmp.rename(out)
        return
    old = out.with_name(f".{out.name}.old-{tmp.name}")
    out.rename(old)
    tmp.rename(out)
    shutil.rmtree(old, ignore_errors=True)


def _size(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def export_run(
    store: Store, run_id: str, options: ExportOptions, progress: Progress | None = None
) -> ExportSummary:
    """Export run ``run_id`` as ``options`` asks into ``options.out``."""
    if options.format not in _WRITERS:
        raise ExportError(f"unknown export format {options.format!r}; expected one of {', '.join(_WRITERS)}")
    run = RunRepo(store).get_run(run_id)
    if run is None:
        raise ExportError(f"no run {run_id!r} in {store.path}")
    out = Path(options.out)
    check_target(out, options.overwrite)
    dropped: Counter[str] = Counter()
    selected = list(select(TrajectoryRepo(store), run_id, options, dropped, progress))
    if not selected:
        reasons = ", ".join(f"{k} {v}" for k, v in sorted(dropped.items())) or "the run has no trajectories"
        raise ExportError(f"run {run_id!r} has no trajectory to export ({reasons})")
    splits = assign(
        [s.trajectory for s in selected], options.validation_fraction, options.split_by, options.split_seed
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    sweep_stale(out)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-{os.getpid()}-", dir=out.parent))
    try:
        work = _Work(store, options, tmp, selected, splits, ImageSink(store.blobs, tmp), dropped)
        _WRITERS[options.format](work)
        if options.format != "jsonl" and work.samples == 0:
            raise ExportError(
                f"run {run_id!r} gave no sample ({', '.join(f'{k} {v}' for k, v in sorted(dropped.items()))})"
            )
        split_counts = dict(sorted(Counter(splits.values()).items()))
        counts = {
            "trajectories": len(selected),
            "steps": sum(len(s.steps) for s in selected),
            "samples": work.samples,
            "images": work.sink.files,
            "splits": split_counts,
            "dropped": dict(sorted(dropped.items())),
        }
        manifest = {"run_id": run_id, "options": options.manifest(), **counts}
        _write_json(tmp / MANIFEST, manifest)
        card = dataset_card(
            run=run,
            run_id=run_id,
            selected=selected,
            splits=splits,
            manifest=options.manifest(),
            files=[*work.files, MANIFEST],
            dropped=counts["dropped"],
            samples=work.samples,
            usage=work.usage,
        )
        (tmp / CARD).write_text(card, encoding="utf-8")
        written = _size(tmp) - work.sink.linked_bytes
        check_target(out, options.overwrite)  # another process may have filled it meanwhile
        _publish(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ExportSummary(
        run_id=run_id,
        format=options.format,
        out=str(out),
        trajectories=counts["trajectories"],
        steps=counts["steps"],
        samples=counts["samples"],
        images=counts["images"],
        image_bytes=work.sink.image_bytes,
        bytes_written=written,
        linked_images=work.sink.linked,
        splits=split_counts,
        dropped=counts["dropped"],
    )
