"""The memory stage's tables: pHash cache, screens, screen_members, neighbors, functionalities.

Ids are deterministic (``stable_id``) and every write is an upsert or a replace inside one
transaction, so a rerun adds no rows. Writing an app's dedup result replaces that app's previous
screens, members and neighbors for the run; a screen that survives (same representative) keeps its
annotation status and functionalities, a screen that disappears takes its functionalities with it.

Just over 400 lines: one repository for the five tables one memory build writes together.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from openmobile_core.store.db import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.store.records.memory import (
    FunctionalityRecord,
    Neighbor,
    ObservationRecord,
    ScreenRecord,
    TransitionRecord,
)
from openmobile_core.store.records.producer import PRODUCER_COLUMNS, Producer

_ALL = object()  # "every app of the run" (global dedup)


def screen_id(run_id: str, app: str, representative_observation_id: str) -> str:
    return stable_id("screen", run_id, app, representative_observation_id)


def neighbor_id(run_id: str, screen: str, neighbor: str, direction: str) -> str:
    return stable_id("nbr", run_id, screen, neighbor, direction)


def functionality_id(screen: str, ordinal: int, type_: str, label: str, description: str) -> str:
    return stable_id("func", screen, ordinal, type_, label, description)


@dataclass(frozen=True, slots=True)
class ScreenWrite:
    """One dedup cluster to write: its representative and members (observation id, similarity)."""

    app: str
    representative_observation_id: str
    phash: str
    ordinal: int
    members: tuple[tuple[str, float], ...]
    gt_state_id: str | None = None  # the majority ground-truth state, when known


@dataclass(frozen=True, slots=True)
class FunctionalityWrite:
    type: str
    label: str
    description: str
    element_bounds: str | None = None


_SCREEN_COLS = (
    "s.id, s.run_id, s.app, s.representative_observation_id, o.screenshot_sha, s.phash, s.member_count, "
    "coalesce(s.ordinal, 0), s.gt_state_id, coalesce(s.annotation_status, 'pending'), s.annotation_error, "
    "s.annotation_error_transient, " + ", ".join(f"s.{c}" for c in PRODUCER_COLUMNS)
)
_FUNC_COLS = (
    "f.id, f.run_id, f.app, f.screen_id, coalesce(f.ordinal, 0), f.type, f.label, f.description, "
    "f.element_bounds, f.embedding_model, " + ", ".join(f"f.{c}" for c in PRODUCER_COLUMNS)
)
_N_PRODUCER = len(PRODUCER_COLUMNS)


def needs_annotation(screen: ScreenRecord, producer: Producer | None = None) -> bool:
    """Whether ``screen`` is to be annotated: not done (pending or failed) or — given the
    ``producer`` configured now — done by another source (another model, backend or prompt
    version, or unknown)."""
    return screen.annotation_status != "done" or (
        producer is not None and not producer.same_source(screen.annotation_producer)
    )


def _screen(row: Sequence[Any]) -> ScreenRecord:
    return ScreenRecord(*row[:-_N_PRODUCER], annotation_producer=Producer.from_columns(*row[-_N_PRODUCER:]))


def _func(row: Sequence[Any]) -> FunctionalityRecord:
    return FunctionalityRecord(*row[:-_N_PRODUCER], producer=Producer.from_columns(*row[-_N_PRODUCER:]))


class MemoryRepo:
    def __init__(self, store: Store) -> None:
        self.store = store

    # exploration inputs -------------------------------------------------------------------------------
    def apps(self, run_id: str) -> list[str]:
        rows = (
            self.store.cursor()
            .execute("SELECT DISTINCT app FROM observations WHERE run_id = ? ORDER BY app", [run_id])
            .fetchall()
        )
        return [r[0] for r in rows]

    def observations(self, run_id: str, app: str | None = None) -> list[ObservationRecord]:
        """The run's observations (of one app, or all) in first-seen order: app, session index, step."""
        sql = (
            "SELECT o.id, o.run_id, o.session_id, coalesce(s.session_index, 0), o.app, o.package, o.step, "
            "o.screenshot_sha, o.gt_state_id FROM observations o "
            "LEFT JOIN sessions s ON s.id = o.session_id WHERE o.run_id = ?"
        )
        params: list[Any] = [run_id]
        if app is not None:
            sql += " AND o.app = ?"
            params.append(app)
        sql += " ORDER BY o.app, coalesce(s.session_index, 0), o.session_id, o.step, o.id"
        return [ObservationRecord(*r) for r in self.store.cursor().execute(sql, params).fetchall()]

    def hierarchy(self, observation_id: str) -> str | None:
        row = (
            self.store.cursor()
            .execute("SELECT hierarchy FROM observations WHERE id = ?", [observation_id])
            .fetchone()
        )
        return row[0] if row else None

    def transitions(self, run_id: str, app: str | None = None) -> list[TransitionRecord]:
        sql = (
            "SELECT t.from_observation_id, t.to_observation_id, t.action_type, t.target_bounds, t.target_label, "
            "t.changed FROM transitions t LEFT JOIN sessions s ON s.id = t.session_id WHERE t.run_id = ?"
        )
        params: list[Any] = [run_id]
        if app is not None:
            sql += " AND t.app = ?"
            params.append(app)
        sql += " ORDER BY t.app, coalesce(s.session_index, 0), t.session_id, t.step, t.id"
        return [TransitionRecord(*r) for r in self.store.cursor().execute(sql, params).fetchall()]

    def transitions_into(self, observation_id: str) -> list[TransitionRecord]:
        """The recorded transitions that ended on ``observation_id``, first recorded first."""
        rows = (
            self.store.cursor()
            .execute(
                "SELECT from_observation_id, to_observation_id, action_type, target_bounds, target_label, "
                "changed FROM transitions WHERE to_observation_id = ? ORDER BY step, id",
                [observation_id],
            )
            .fetchall()
        )
        return [TransitionRecord(*r) for r in rows]

    def observation_sha(self, observation_id: str) -> str | None:
        row = (
            self.store.cursor()
            .execute("SELECT screenshot_sha FROM observations WHERE id = ?", [observation_id])
            .fetchone()
        )
        return row[0] if row else None

    # pHash cache ---------------------------------------------------------------------------------------
    def phashes(self, run_id: str, spec: str, app: str | None = None) -> dict[str, str]:
        sql = (
            "SELECT p.observation_id, p.phash FROM observation_phashes p "
            "JOIN observations o ON o.id = p.observation_id WHERE p.run_id = ? AND p.spec = ?"
        )
        params: list[Any] = [run_id, spec]
        if app is not None:
            sql += " AND o.app = ?"
            params.append(app)
        return dict(self.store.cursor().execute(sql, params).fetchall())

    def put_phashes(self, run_id: str, spec: str, hashes: Mapping[str, str]) -> int:
        rows = [{"observation_id": o, "spec": spec, "run_id": run_id, "phash": h} for o, h in hashes.items()]
        return self.store.upsert("observation_phashes", rows, key=("observation_id", "spec"))

    # dedup output --------------------------------------------------------------------------------------
    def replace_screens(
        self,
        run_id: str,
        app: str | None,
        screens: Sequence[ScreenWrite],
        neighbors: Iterable[Neighbor],
    ) -> dict[str, str]:
        """Replace the dedup result of ``app`` (None: the whole run, for global dedup) in one
        transaction. ``neighbors`` name screens by representative observation id. Returns
        representative observation id → screen id."""
        scope = _ALL if app is None else app
        ids = {
            s.representative_observation_id: screen_id(run_id, s.app, s.representative_observation_id)
            for s in screens
        }
        screen_rows = [
            {
                "id": ids[s.representative_observation_id],
                "run_id": run_id,
                "app": s.app,
                "representative_observation_id": s.representative_observation_id,
                "phash": s.phash,
                "member_count": len(s.members),
                "gt_state_id": s.gt_state_id,
                "ordinal": s.ordinal,
            }
            for s in screens
        ]
        member_rows = [
            {
                "screen_id": ids[s.representative_observation_id],
                "observation_id": o,
                "run_id": run_id,
                "similarity": sim,
            }
            for s in screens
            for o, sim in s.members
        ]
        app_of = {ids[s.representative_observation_id]: s.app for s in screens}
        neighbor_rows = []
        for n in neighbors:
            a, b = ids[n.screen_id], ids[n.neighbor_id]
            neighbor_rows.append(
                {
                    "id": neighbor_id(run_id, a, b, n.direction),
                    "run_id": run_id,
                    "app": app_of[a],
                    "screen_id": a,
                    "neighbor_id": b,
                    "direction": n.direction,
                    "transition_count": n.transition_count,
                }
            )
        where, params = (
            ("run_id = ?", [run_id]) if scope is _ALL else ("run_id = ? AND app = ?", [run_id, app])
        )
        with self.store.transaction() as cur:
            old = {r[0] for r in cur.execute(f"SELECT id FROM screens WHERE {where}", params).fetchall()}
            gone = sorted(old - set(ids.values()))
            if gone:
                cur.execute("DELETE FROM functionalities WHERE list_contains(?, screen_id)", [gone])
                cur.execute("DELETE FROM screens WHERE list_contains(?, id)", [gone])
            # Members: of this scope's screens, and of this scope's observations in any screen.
            cur.execute(
                f"DELETE FROM screen_members WHERE run_id = ? AND (screen_id IN (SELECT id FROM screens WHERE {where}) "
                f"OR list_contains(?, screen_id) OR observation_id IN (SELECT id FROM observations WHERE {where}))",
                [run_id, *params, gone, *params],
            )
            cur.execute(f"DELETE FROM neighbors WHERE {where}", params)
            # Update only the dedup columns: a surviving screen keeps its annotation status.
            self.store.upsert("screens", screen_rows, cur=cur)
            self.store.upsert("screen_members", member_rows, key=("screen_id", "observation_id"), cur=cur)
            self.store.upsert("neighbors", neighbor_rows, cur=cur)
        return ids

    def screens(self, run_id: str, app: str | None = None) -> list[ScreenRecord]:
        sql = (
            f"SELECT {_SCREEN_COLS} FROM screens s "
            "JOIN observations o ON o.id = s.representative_observation_id WHERE s.run_id = ?"
        )
        params: list[Any] = [run_id]
        if app is not None:
            sql += " AND s.app = ?"
            params.append(app)
        sql += " ORDER BY s.app, s.ordinal, s.id"
        return [_screen(r) for r in self.store.cursor().execute(sql, params).fetchall()]

    def screen(self, screen: str) -> ScreenRecord | None:
        row = (
            self.store.cursor()
            .execute(
                f"SELECT {_SCREEN_COLS} FROM screens s "
                "JOIN observations o ON o.id = s.representative_observation_id WHERE s.id = ?",
                [screen],
            )
            .fetchone()
        )
        return _screen(row) if row else None

    def members(self, screen: str) -> list[tuple[str, float]]:
        """(observation id, similarity to the representative) in first-seen order."""
        rows = (
            self.store.cursor()
            .execute(
                "SELECT m.observation_id, m.similarity FROM screen_members m "
                "JOIN observations o ON o.id = m.observation_id LEFT JOIN sessions s ON s.id = o.session_id "
                "WHERE m.screen_id = ? ORDER BY coalesce(s.session_index, 0), o.session_id, o.step, o.id",
                [screen],
            )
            .fetchall()
        )
        return [(r[0], r[1]) for r in rows]

    def assignment(self, run_id: str, app: str | None = None) -> dict[str, str]:
        """observation id → screen id for the run's (or app's) screens."""
        sql = "SELECT m.observation_id, m.screen_id FROM screen_members m JOIN screens s ON s.id = m.screen_id WHERE s.run_id = ?"
        params: list[Any] = [run_id]
        if app is not None:
            sql += " AND s.app = ?"
            params.append(app)
        return dict(self.store.cursor().execute(sql, params).fetchall())

    def neighbors(self, run_id: str, app: str | None = None) -> list[Neighbor]:
        sql = "SELECT screen_id, neighbor_id, direction, transition_count FROM neighbors WHERE run_id = ?"
        params: list[Any] = [run_id]
        if app is not None:
            sql += " AND app = ?"
            params.append(app)
        sql += " ORDER BY screen_id, direction, transition_count DESC, neighbor_id"
        return [Neighbor(*r) for r in self.store.cursor().execute(sql, params).fetchall()]

    # annotation ---------------------------------------------------------------------------------------
    def screens_to_annotate(
        self, run_id: str, app: str | None = None, producer: Producer | None = None
    ) -> list[ScreenRecord]:
        """Screens whose annotation is not done (pending or failed) — or, given the ``producer``
        configured now, done by another source (another model, backend or prompt version, or
        unknown) — first seen first."""
        return [s for s in self.screens(run_id, app) if needs_annotation(s, producer)]

    def replace_functionalities(
        self, run_id: str, screen: str, items: Sequence[FunctionalityWrite], producer: Producer | None = None
    ) -> list[str]:
        """Store a screen's annotation (replacing any earlier one) and who produced it, and mark it
        done, atomically. ``producer`` goes on every row and on the screen (None: unknown)."""
        made_by = producer.columns() if producer is not None else dict.fromkeys(PRODUCER_COLUMNS)
        row = self.store.cursor().execute("SELECT app FROM screens WHERE id = ?", [screen]).fetchone()
        if row is None:
            raise KeyError(f"no screen {screen!r}")
        app = row[0]
        rows = []
        for i, item in enumerate(items):
            rows.append(
                {
                    "id": functionality_id(screen, i, item.type, item.label, item.description),
                    "run_id": run_id,
                    "app": app,
                    "screen_id": screen,
                    "ordinal": i,
                    "type": item.type,
                    "label": item.label,
                    "description": item.description,
                    "element_bounds": item.element_bounds,
                    **made_by,
                }
            )
        keep = [r["id"] for r in rows]
        with self.store.transaction() as cur:
            cur.execute(
                "DELETE FROM functionalities WHERE screen_id = ? AND NOT list_contains(?, id)", [screen, keep]
            )
            # Known ids keep their embedding (the text, part of the id, did not change; the rows
            # carry no embedding column) but take the new producer.
            self.store.upsert("functionalities", rows, cur=cur)
            assign = ", ".join(f"{c} = ?" for c in PRODUCER_COLUMNS)
            cur.execute(
                "UPDATE screens SET annotation_status = 'done', annotation_error = NULL, "
                f"annotation_error_transient = NULL, {assign} WHERE id = ?",
                [*made_by.values(), screen],
            )
        return keep

    def mark_annotation_failed(self, screen: str, error: str, *, transient: bool = False) -> None:
        """Record a failed annotation; an earlier annotation (and its producer) stays in place."""
        with self.store.transaction() as cur:
            cur.execute(
                "UPDATE screens SET annotation_status = 'failed', annotation_error = ?, "
                "annotation_error_transient = ? WHERE id = ?",
                [error[:2000], transient, screen],
            )

    def functionalities(self, run_id: str, app: str | None = None) -> list[FunctionalityRecord]:
        """Functionalities of the run (or app) ordered by screen (first seen first), then position."""
        sql = (
            f"SELECT {_FUNC_COLS} FROM functionalities f JOIN screens s ON s.id = f.screen_id "
            "WHERE f.run_id = ?"
        )
        params: list[Any] = [run_id]
        if app is not None:
            sql += " AND f.app = ?"
            params.append(app)
        sql += " ORDER BY f.app, s.ordinal, f.screen_id, f.ordinal, f.id"
        return [_func(r) for r in self.store.cursor().execute(sql, params).fetchall()]

    def embeddings(self, run_id: str, app: str | None, model: str) -> dict[str, np.ndarray]:
        """functionality id → float32 vector, for those embedded with ``model``."""
        sql = (
            "SELECT id, embedding FROM functionalities WHERE run_id = ? AND embedding_model = ? "
            "AND embedding IS NOT NULL"
        )
        params: list[Any] = [run_id, model]
        if app is not None:
            sql += " AND app = ?"
            params.append(app)
        return {
            r[0]: np.asarray(r[1], dtype=np.float32)
            for r in self.store.cursor().execute(sql, params).fetchall()
        }

    def missing_embeddings(self, run_id: str, app: str | None, model: str) -> list[FunctionalityRecord]:
        return [f for f in self.functionalities(run_id, app) if f.embedding_model != model]

    def put_embeddings(self, model: str, vectors: Mapping[str, np.ndarray]) -> int:
        """Attach vectors (float32) and their model name to functionalities, in one statement."""
        if not vectors:
            return 0
        ids = list(vectors)
        matrix = np.stack([np.asarray(vectors[i], dtype=np.float32) for i in ids])
        with self.store.transaction() as cur:
            cur.execute(
                "UPDATE functionalities AS f SET embedding = v.emb, embedding_model = ? "
                "FROM (SELECT unnest(?::VARCHAR[]) AS id, unnest(?::FLOAT[][]) AS emb) AS v WHERE f.id = v.id",
                [model, ids, matrix.tolist()],
            )
        return len(ids)
