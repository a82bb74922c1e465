"""The data-dir diff itself: equal data with different timings is equal; a changed, extra or duplicated row shows."""

from __future__ import annotations

from openmobile_core.store.db import Store
from tests.reliability.datadiff import diff_data_dirs


def _fill(data_dir, *, created: str, value: float = 1.0, extra: bool = False) -> None:
    with Store(data_dir) as store:
        row = {"id": "m1", "run_id": "r", "stage": "explore", "app": "a", "name": "steps", "value": value}
        rows = [row | {"created_at": created}]
        if extra:
            rows.append(row | {"id": "m2", "created_at": created})
        store.upsert("metrics", rows)
        store.blobs.put(f"screen {value}".encode())


def test_timing_columns_do_not_count_but_values_rows_and_blobs_do(tmp_path):
    a, b, c, d = (tmp_path / n for n in "abcd")
    _fill(a, created="2026-01-01 00:00:00")
    _fill(b, created="2026-02-02 00:00:00")  # only a volatile column differs
    assert diff_data_dirs(a, b).empty, str(diff_data_dirs(a, b))

    _fill(c, created="2026-01-01 00:00:00", value=2.0)
    changed = diff_data_dirs(a, c)
    assert set(changed.tables) == {"metrics"} and changed.blobs_only_in_b and changed.blobs_only_in_a
    assert "metrics: 1 rows only in the reference, 1 only in the other" in str(changed)

    _fill(d, created="2026-01-01 00:00:00", extra=True)
    extra = diff_data_dirs(a, d)
    assert extra.tables["metrics"][0] == [] and len(extra.tables["metrics"][1]) == 1
