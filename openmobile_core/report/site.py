"""Writes the report site of a run: ``index.html`` (summary, stages, apps, statistics, analysis plots),
one page per app (screen gallery, transition graph, tasks), paginated trajectory lists and one page
per trajectory (each step's screenshot with its action marked).

The site is built in a temporary sibling directory and moved into place whole, so a failed build
never leaves half a report; an existing directory is replaced only when it holds an earlier report.
"""

from __future__ import annotations

import json
import re
import shutil
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape
from PIL import Image

from openmobile_core.analysis.stats import dataset_stats
from openmobile_core.errors import ConfigError
from openmobile_core.report.graph import draw_graph
from openmobile_core.report.images import ImageSink
from openmobile_core.store import Store
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import TrajectoryRecord
from openmobile_core.store.records.tasks import TaskRecord
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.tasks import TaskRepo
from openmobile_core.ui.actions import format_tool_call

MARKER_FILE = "report.json"
STAT_ROWS = (
    "instructions", "trajectories", "kept_trajectories", "steps", "samples", "steps_per_trajectory",
    "reasoning_words_per_step", "apps", "functionalities", "functionalities_touched",
    "cost_per_accepted_task", "cost_per_kept_step",
)  # fmt: skip


@dataclass(frozen=True, slots=True)
class ReportSummary:
    out: Path
    pages: int
    images: int
    missing_images: int
    trajectories: int


def _env() -> Environment:
    return Environment(
        loader=PackageLoader("openmobile_core.report", "templates"),
        autoescape=select_autoescape(["j2", "html"]),
        undefined=StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )


def slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)


def _producer(p: Producer | None) -> str:
    return "unknown" if p is None else f"{p.backend}: {p.describe()}"


def _success(t: TrajectoryRecord) -> tuple[str, str]:
    if t.success is None:
        return "unknown", "unknown"
    return ("success", "ok") if t.success else ("failure", "bad")


def _task_row(t: TaskRecord) -> dict[str, Any]:
    sc = t.scores
    return {
        "strategy": t.strategy,
        "instruction": t.instruction,
        "reason": t.reason,
        "scores": "" if sc is None else f"{sc.complexity}/{sc.clarity}/{sc.reasonableness}",
        "goal": f"{t.goal.status} ({len(t.goal.checks)} checks)",
        "producer": _producer(t.producer),
    }


class _Site:
    def __init__(self, store: Store, run_id: str, root: Path, page_size: int) -> None:
        self.store, self.run_id, self.root, self.page_size = store, run_id, root, page_size
        self.env = _env()
        self.sink = ImageSink(root, store.blobs)
        self.pages = 0
        run = RunRepo(store).get_run(run_id)
        if run is None:
            raise ConfigError(f"no run {run_id!r} in the store")
        self.run = run
        self.memory = MemoryRepo(store)
        self.tasks = TaskRepo(store).tasks(run_id)
        self.trajectory_repo = TrajectoryRepo(store)
        self.trajectories = self.trajectory_repo.trajectories(run_id)
        names = sorted(
            set(self.memory.apps(run_id)) | {t.app for t in self.tasks} | {t.app for t in self.trajectories}
        )
        self.apps = [{"id": a, "label": a, "page": f"app-{slug(a)}.html"} for a in names]
        self.app_page = {a["id"]: a["page"] for a in self.apps}

    def render(
        self, template: str, name: str, apps: list[dict[str, Any]] | None = None, **context: Any
    ) -> None:
        html = self.env.get_template(template).render(run=self.run, apps=apps or self.apps, **context)
        (self.root / name).write_text(html, encoding="utf-8")
        self.pages += 1

    # pages -------------------------------------------------------------------------------------
    def app_pages(self) -> list[dict[str, Any]]:
        rows = []
        by_app: dict[str, list[TaskRecord]] = defaultdict(list)
        for t in self.tasks:
            by_app[t.app].append(t)
        for a in self.apps:
            app = a["id"]
            screens = self.memory.screens(self.run_id, app)
            funcs = defaultdict(list)
            for f in self.memory.functionalities(self.run_id, app):
                funcs[f.screen_id].append({"type": f.type, "label": f.label, "description": f.description})
            cards = [
                {"ordinal": s.ordinal, "thumb": self.sink.thumbnail(s.screenshot_sha), "members": s.member_count,
                 "annotation": s.annotation_status, "functionalities": funcs.get(s.id, [])}
                for s in sorted(screens, key=lambda s: s.ordinal)
            ]  # fmt: skip
            graph = None
            if screens:
                graph_name = f"img/graph-{slug(app)}.png"
                draw_graph(
                    screens, self.memory.neighbors(self.run_id, app), self.root / graph_name,
                    lambda s: self._thumb_bytes(s.screenshot_sha), title=f"{app}: {len(screens)} screens",
                )  # fmt: skip
                graph = graph_name
            tasks = by_app.get(app, [])
            accepted = [_task_row(t) for t in tasks if t.status == "accepted"]
            filtered = [_task_row(t) for t in tasks if t.status != "accepted"]
            page = {"label": a["label"], "graph": graph, "screen_cards": cards, "accepted": accepted,
                    "filtered": filtered}  # fmt: skip
            self.render("app.j2", a["page"], app=page)
            trajs = [t for t in self.trajectories if t.app == app]
            rows.append({
                **a, "screens": len(screens), "functionalities": sum(len(v) for v in funcs.values()),
                "accepted": len(accepted), "filtered": len(filtered), "trajectories": len(trajs),
                "successful": sum(bool(t.success) for t in trajs),
            })  # fmt: skip
        return rows

    def _thumb_bytes(self, sha: str) -> bytes | None:
        rel = self.sink.thumbnail(sha)
        return None if rel is None else (self.root / rel).read_bytes()

    def trajectory_pages(self) -> None:
        total = len(self.trajectories)
        n_pages = max(1, -(-total // self.page_size))
        for page in range(1, n_pages + 1):
            chunk = self.trajectories[(page - 1) * self.page_size : page * self.page_size]
            rows = []
            for t in chunk:
                text, cls = _success(t)
                rows.append({**_traj_fields(t), "page": f"traj-{slug(t.id)}.html", "success_text": text,
                             "success_class": cls})  # fmt: skip
            self.render(
                "trajectories.j2", f"trajectories-{page}.html",
                page=page, pages=list(range(1, n_pages + 1)), rows=rows, total=total,
            )  # fmt: skip
        for t in self.trajectories:
            self.trajectory_page(t)

    def trajectory_page(self, t: TrajectoryRecord) -> None:
        steps = []
        for s in self.trajectory_repo.steps(t.id):
            steps.append({
                "index": s.index, "actor": s.actor, "image": self.sink.step(s.screenshot_sha, s.action),
                "thought": s.thought, "summary": s.summary, "action": format_tool_call(s.action),
                "rewritten": s.rewritten_thought, "rewrite_producer": _producer(s.rewrite_producer),
                "other": format_tool_call(s.other_action) if s.other_action else None,
                "monitor": s.monitor, "intervention": s.intervention, "error_recovery": s.error_recovery,
                "distance": s.distance, "producer": _producer(s.producer),
            })  # fmt: skip
        text, cls = _success(t)
        view = {
            **_traj_fields(t), "app_page": self.app_page.get(t.app, "index.html"), "app_label": t.app,
            "success_text": text, "success_class": cls, "success_source": t.success_source,
            "verified": t.verified_success, "judge": t.judge_success, "claimed": t.agent_claimed_success,
            "answer": t.answer, "status": t.status, "error": t.error, "expert_model": t.expert_model,
            "learner_model": t.learner_model,
        }  # fmt: skip
        final = self.sink.thumbnail(t.final_screenshot_sha, 320) if t.final_screenshot_sha else None
        self.render("trajectory.j2", f"traj-{slug(t.id)}.html", t=view, steps=steps, final=final)

    def index(self, app_rows: list[dict[str, Any]], analysis_dir: Path | None) -> None:
        shards = RunRepo(self.store).shards(run_id=self.run_id)
        stages: dict[str, Counter] = defaultdict(Counter)
        errors: dict[str, str] = {}
        for s in shards:
            stages[s.stage][s.status] += 1
            if s.status == "failed" and s.last_error:
                errors[s.stage] = f"{s.app}: {s.last_error[:160]}"
        stage_rows = [
            {"stage": k, "total": sum(c.values()), "done": c["done"], "failed": c["failed"],
             "other": sum(c.values()) - c["done"] - c["failed"], "error": errors.get(k, "")}
            for k, c in sorted(stages.items())
        ]  # fmt: skip
        stats = dataset_stats(self.store, self.run_id)
        data = stats.to_dict()

        def fmt(v: Any) -> str:
            return "—" if v is None else f"{v:.3g}" if isinstance(v, float) else str(v)

        stat_rows = [(k, fmt(data[k]), fmt(stats.paper.get(k))) for k in STAT_ROWS]
        for group in (
            "error_recoveries_per_trajectory",
            "interventions_per_trajectory",
            "success_by_strategy",
        ):
            stat_rows += [(f"{group} [{k}]", fmt(v), "") for k, v in data[group].items()]
        plots, notes = self._analysis(analysis_dir)
        counts = [(k, v) for k, v in self.store.table_counts(self.run_id).items() if v]
        self.render("index.j2", "index.html", apps=app_rows, counts=counts, stages=stage_rows,
                    stats=stat_rows, plots=plots, analysis_notes=notes)  # fmt: skip

    def _analysis(self, analysis_dir: Path | None) -> tuple[list[dict[str, str]], list[str]]:
        plots: list[dict[str, str]] = []
        notes: list[str] = []
        if analysis_dir is None or not analysis_dir.is_dir():
            return plots, notes
        (self.root / "plots").mkdir(exist_ok=True)
        for png in sorted(analysis_dir.glob("*.png")):
            try:
                Image.open(png).verify()
            except OSError:
                notes.append(f"{png.name}: not a readable PNG, left out")
                continue
            shutil.copyfile(png, self.root / "plots" / png.name)
            plots.append({"src": f"plots/{png.name}", "name": png.stem.replace("_", " ")})
        overlap = analysis_dir / "overlap.json"
        if overlap.is_file():
            o = json.loads(overlap.read_text(encoding="utf-8"))
            notes.append(
                f"overlap ({o['model']}): {o['share_above']:.1%} of {o['synthetic_count']} instructions above "
                f"{o['threshold']:g} against {o['benchmark_count']} benchmark instructions, mean {o['mean']:.3f}"
            )
        cov = analysis_dir / "coverage.json"
        if cov.is_file():
            c = json.loads(cov.read_text(encoding="utf-8"))
            notes.append(
                f"coverage (decomposer {c['decomposer']}): {len(c['covered'])} of "
                f"{len(c['benchmark_functionalities'])} benchmark functionalities at cosine ≥ {c['threshold']:g}"
            )
        return plots, notes


def _traj_fields(t: TrajectoryRecord) -> dict[str, Any]:
    return {"id": t.id, "app": t.app, "strategy": t.strategy, "round": t.round, "steps": t.steps,
            "expert_steps": t.expert_steps, "learner_steps": t.learner_steps, "interventions": t.interventions,
            "error_recoveries": t.error_recoveries, "end_reason": t.end_reason, "instruction": t.instruction}  # fmt: skip


def _check_target(out: Path) -> None:
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / MARKER_FILE).is_file())):
        raise ConfigError(f"{out} exists and is not an earlier report: choose another --out")


def write_report(
    store: Store, run_id: str, out: Path, *, analysis_dir: Path | None = None, page_size: int = 50
) -> ReportSummary:
    """Build the report of ``run_id`` into ``out`` (replacing an earlier report there)."""
    out = Path(out)
    _check_target(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.building"
    old = out.parent / f".{out.name}.replaced"  # an earlier report on its way out
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.rmtree(old, ignore_errors=True)
    tmp.mkdir()
    try:
        site = _Site(store, run_id, tmp, page_size)
        rows = site.app_pages()
        site.trajectory_pages()
        site.index(rows, analysis_dir)
        summary = {"run": run_id, "pages": site.pages, "images": site.sink.written,
                   "missing_images": site.sink.missing, "trajectories": len(site.trajectories),
                   "bad_images": dict(sorted(site.sink.bad.items()))}  # fmt: skip
        (tmp / MARKER_FILE).write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    except BaseException:  # any failure (an interrupt too) leaves no half-built site behind
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    # Moved aside in one rename, deleted after: deleting it in place, a kill part way through left a
    # folder without its marker that every later report refused to replace.
    if out.exists():
        out.rename(old)
    tmp.rename(out)
    shutil.rmtree(old, ignore_errors=True)
    return ReportSummary(
        out, summary["pages"], summary["images"], summary["missing_images"], summary["trajectories"]
    )
