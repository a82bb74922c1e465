"""Prefect tasks: export one run's trajectories as a dataset, and import the official code's rollouts."""

from __future__ import annotations

import threading
from pathlib import Path

from prefect import task
from prefect.cache_policies import NO_CACHE

from openmobile_core.config import Settings
from openmobile_core.export.official import import_official
from openmobile_core.export.options import ExportOptions
from openmobile_core.export.run import export_run
from tasks.runtime import store_for

# out path → (trajectories read, of total): what the CLI's progress bar polls while the flow runs.
_progress: dict[str, tuple[int, int]] = {}
_lock = threading.Lock()


def export_progress(out: Path | str) -> tuple[int, int]:
    with _lock:
        return _progress.get(str(Path(out).resolve()), (0, 0))


@task(name="export-run", cache_policy=NO_CACHE, task_run_name="export:{run_id}")
def export_run_task(run_id: str, settings: Settings, options: ExportOptions) -> dict:
    key = str(Path(options.out).resolve())

    def progress(done: int, total: int) -> None:
        with _lock:
            _progress[key] = (done, total)

    return export_run(store_for(settings.data_dir), run_id, options, progress).as_dict()


@task(name="import-official", cache_policy=NO_CACHE, task_run_name="import-official:{run_id}")
def import_official_task(run_id: str, settings: Settings, source: str) -> dict:
    return import_official(store_for(settings.data_dir), Path(source), run_id).as_dict()
