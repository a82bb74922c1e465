"""Sessions, observations, transitions and the per-app blacklist of exploration."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

from openmobile_core.store.db import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.store.records.exploration import SessionRecord, StepHistory


def session_id(run_id: str, app: str, index: int) -> str:
    return stable_id("sess", run_id, app, index)


def observation_id(session: str, step: int) -> str:
    return stable_id("obs", session, step)


def transition_id(session: str, step: int) -> str:
    return stable_id("tr", session, step)


class ExplorationRepo:
    def __init__(self, store: Store) -> None:
        self.store = store

    def write_session(self, record: SessionRecord) -> None:
        with self.store.transaction() as cur:
            self.store.upsert("observations", [asdict(o) for o in record.observations], cur=cur)
            self.store.upsert("transitions", [asdict(t) for t in record.transitions], cur=cur)
            if record.blacklist:
                # hits: how many written sessions blacklisted this element (a rerun of a written
                # session never happens: done sessions are skipped).
                cur.executemany(
                    "INSERT INTO blacklist (id, run_id, app, signature, label, hits) VALUES (?, ?, ?, ?, ?, 1) "
                    "ON CONFLICT (id) DO UPDATE SET hits = blacklist.hits + 1",
                    [[b.id, b.run_id, b.app, b.signature, b.label] for b in record.blacklist],
                )
            # The session row goes last: its presence marks the session complete for resume.
            self.store.upsert("sessions", [asdict(record.session)], cur=cur)

    def done_sessions(self, run_id: str, app: str) -> set[int]:
        rows = (
            self.store.cursor()
            .execute("SELECT session_index FROM sessions WHERE run_id = ? AND app = ?", [run_id, app])
            .fetchall()
        )
        return {r[0] for r in rows}

    def blacklist(self, run_id: str, app: str) -> set[str]:
        rows = (
            self.store.cursor()
            .execute("SELECT signature FROM blacklist WHERE run_id = ? AND app = ?", [run_id, app])
            .fetchall()
        )
        return {r[0] for r in rows}

    def step_history(self, run_id: str, app: str) -> list[StepHistory]:
        """Every stored step of the app's sessions in the order they were taken, with the screen it
        was taken on (a resumed shard replays them to rebuild its ledger)."""
        rows = (
            self.store.cursor()
            .execute(
                """
            SELECT s.session_index, t.step, t.action_type, t.target_signature, t.changed, t.left_app,
                   o.hierarchy, o.package
            FROM transitions t
            JOIN sessions s ON s.id = t.session_id
            JOIN observations o ON o.id = t.from_observation_id
            WHERE t.run_id = ? AND t.app = ?
            ORDER BY s.session_index, t.step
            """,
                [run_id, app],
            )
            .fetchall()
        )
        return [
            StepHistory(r[0], r[1], r[2], r[3], bool(r[4]), bool(r[5]), r[6] or "", r[7] or "") for r in rows
        ]

    def noop_steps(self, run_id: str) -> dict[str, tuple[int, int]]:
        """Per app: (no-op steps, steps). A no-op step is one whose next screen equals its screen
        (``changed`` is false: the same nodes, texts, states and bounds in the same package)."""
        rows = (
            self.store.cursor()
            .execute(
                "SELECT app, count(*) FILTER (WHERE NOT changed), count(*) FROM transitions "
                "WHERE run_id = ? GROUP BY app ORDER BY app",
                [run_id],
            )
            .fetchall()
        )
        return {r[0]: (int(r[1]), int(r[2])) for r in rows}

    def noop_share(self, run_id: str) -> float | None:
        """The run's share of no-op steps over every app (``None`` before any step)."""
        counts = self.noop_steps(run_id).values()
        total = sum(n for _, n in counts)
        return sum(k for k, _ in counts) / total if total else None

    def app_summary(self, run_id: str) -> list[dict[str, Any]]:
        """Per app: sessions, observations, transitions, distinct elements acted on, left-app count,
        no-op steps (next screen equal to the screen), distinct ground-truth states."""
        rows = (
            self.store.cursor()
            .execute(
                """
            SELECT s.app,
                   count(DISTINCT s.id) AS sessions,
                   (SELECT count(*) FROM observations o WHERE o.run_id = s.run_id AND o.app = s.app),
                   (SELECT count(*) FROM transitions t WHERE t.run_id = s.run_id AND t.app = s.app),
                   (SELECT count(DISTINCT target_signature) FROM transitions t
                     WHERE t.run_id = s.run_id AND t.app = s.app AND target_signature IS NOT NULL),
                   (SELECT count(*) FROM transitions t WHERE t.run_id = s.run_id AND t.app = s.app AND t.left_app),
                   (SELECT count(*) FROM transitions t
                     WHERE t.run_id = s.run_id AND t.app = s.app AND NOT t.changed),
                   (SELECT count(DISTINCT gt_state_id) FROM observations o
                     WHERE o.run_id = s.run_id AND o.app = s.app)
            FROM sessions s WHERE s.run_id = ? GROUP BY s.app, s.run_id ORDER BY s.app
            """,
                [run_id],
            )
            .fetchall()
        )
        keys = (
            "app",
            "sessions",
            "observations",
            "transitions",
            "distinct_elements",
            "left_app",
            "noop_steps",
            "gt_states",
        )
        return [dict(zip(keys, r, strict=True)) for r in rows]

    def transitions_with_blobs(self, run_id: str) -> list[tuple[str, str, str, str]]:
        """(transition id, from sha, to sha, app) for integrity checks."""
        return (
            self.store.cursor()
            .execute(
                """
            SELECT t.id, a.screenshot_sha, b.screenshot_sha, t.app FROM transitions t
            LEFT JOIN observations a ON a.id = t.from_observation_id
            LEFT JOIN observations b ON b.id = t.to_observation_id
            WHERE t.run_id = ?
            """,
                [run_id],
            )
            .fetchall()
        )

    def gt_states(self, run_id: str, app: str | None = None) -> set[str]:
        sql = "SELECT DISTINCT gt_state_id FROM observations WHERE run_id = ? AND gt_state_id IS NOT NULL"
        params: list[Any] = [run_id]
        if app:
            sql += " AND app = ?"
            params.append(app)
        return {r[0] for r in self.store.cursor().execute(sql, params).fetchall()}
