"""``openmobile synthesize`` (tasks from a run's memory) and ``openmobile tasks`` (list, compare, show)."""

from __future__ import annotations

import json
from enum import StrEnum
from typing import Annotated, Any

import typer
from rich.table import Table

from openmobile_cli.context import console, ctx_of, fail, print_table, require_run, run_store
from openmobile_cli.summaries import report
from openmobile_core.config import Settings
from openmobile_core.errors import OpenMobileError
from openmobile_core.store.records.tasks import TaskRecord
from openmobile_core.store.tasks import TaskRepo


class Status(StrEnum):
    accepted = "accepted"
    filtered = "filtered"
    pending = "pending"


class Strategy(StrEnum):
    memory = "memory"
    coupled = "coupled"
    reverse = "reverse"


tasks_app = typer.Typer(help="Synthesized tasks: list and compare strategies, or show one task whole.")


def synthesis_rows(settings: Settings, run: str) -> list[dict[str, Any]]:
    """Per app and strategy: tasks generated, accepted, and the two best accepted instructions."""
    by: dict[tuple[str, str], list[TaskRecord]] = {}
    for t in TaskRepo(run_store(settings)).tasks(run):
        by.setdefault((t.app, t.strategy), []).append(t)
    rows = []
    for (app, strategy), tasks in sorted(by.items()):
        accepted = sorted(
            (t for t in tasks if t.status == "accepted"),
            key=lambda t: (-(t.scores.total if t.scores else 0), t.id),
        )
        rows.append(
            {
                "app": app,
                "strategy": strategy,
                "generated": len(tasks),
                "accepted": len(accepted),
                "examples": [t.instruction for t in accepted[:2]],
            }
        )
    return rows


def print_synthesis(settings: Settings, run: str) -> None:
    table = Table(title=f"tasks of run {run}: accepted per app, with two examples")
    for column in ("app", "strategy", "generated", "accepted", "example 1", "example 2"):
        table.add_column(column, no_wrap=column == "app")
    for r in synthesis_rows(settings, run):
        examples = [*r["examples"], "", ""][:2]
        table.add_row(r["app"], r["strategy"], str(r["generated"]), str(r["accepted"]), *examples)
    print_table(table)


def run_synthesize(
    settings: Settings,
    run: str,
    apps: list[str] | None = None,
    seed: int | None = None,
    strategy: str | None = None,
    max_screens: int | None = None,
) -> dict:
    from flows.entry import run_settings
    from flows.sharding import summary_of
    from flows.synthesize import synthesis_settings, synthesize_flow, synthesize_targets

    try:
        # An unknown strategy or app, a run without memory or a conflicting seed fails before the flow.
        checked = run_settings(
            synthesis_settings(settings, strategy, max_screens), run, seed, must_exist=True
        )
        synthesize_targets(checked, run, apps)
        with console.status(f"synthesizing tasks of run {run} ({checked.synthesis.strategy})"):
            return summary_of(
                lambda: synthesize_flow(
                    run=run,
                    apps=apps,
                    config=settings.model_dump(mode="json"),
                    seed=seed,
                    strategy=strategy,
                    max_screens=max_screens,
                )
            )
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None


def _task_dict(t: TaskRecord) -> dict[str, Any]:
    def producer(p) -> dict | None:
        return None if p is None else {"backend": p.backend, "model": p.model, "prompt_id": p.prompt_id,
                                       "prompt_version": p.prompt_version, "call_id": p.call_id}  # fmt: skip

    scores = t.scores
    return {
        "id": t.id,
        "run": t.run_id,
        "app": t.app,
        "strategy": t.strategy,
        "status": t.status,
        "reason": t.reason,
        "instruction": t.instruction,
        "reasoning": t.reasoning,
        "goal": t.goal.to_dict(),
        "scores": None
        if scores is None
        else {
            "complexity": scores.complexity,
            "clarity": scores.clarity,
            "reasonableness": scores.reasonableness,
            "total": scores.total,
            "reason": scores.reason,
            "producer": producer(scores.producer),
        },
        "seed": t.seed,
        "source_id": t.source_id,
        "source_screen_id": t.source_screen_id,
        "producer": producer(t.producer),
        "goal_producer": producer(t.goal_producer),
        "provenance": t.provenance,
    }


@tasks_app.callback(invoke_without_command=True)
def tasks_list(
    ctx: typer.Context,
    run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
    app: Annotated[str | None, typer.Option("--app", help="only this app package")] = None,
    status: Annotated[Status | None, typer.Option(help="accepted | filtered | pending")] = None,
    strategy: Annotated[Strategy | None, typer.Option(help="memory | coupled | reverse")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="one JSON array")] = False,
    as_jsonl: Annotated[bool, typer.Option("--jsonl", help="one JSON object per line")] = False,
) -> None:
    """A run's tasks, and a comparison of strategies (counts per strategy × status, accept rate)."""
    if ctx.invoked_subcommand is not None:
        return
    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    repo = TaskRepo(run_store(settings))
    if app is not None and app not in repo.apps(run):
        raise fail(
            f"run {run!r} has no tasks for app {app!r}; apps with tasks: {', '.join(repo.apps(run)) or 'none'}",
            2,
        )
    tasks = repo.tasks(run, app, strategy.value if strategy else None, status.value if status else None)
    if as_json or as_jsonl:
        rows = [_task_dict(t) for t in tasks]
        typer.echo(json.dumps(rows) if as_json else "\n".join(json.dumps(r) for r in rows))
        return
    if not repo.counts(run):
        console.print(f"run {run} has no tasks yet: run `openmobile synthesize --run {run}`")
        return
    compare = Table(title=f"strategies of run {run}: tasks per status")
    for column in ("strategy", "accepted", "filtered", "pending", "accept rate", "mean score (accepted)"):
        compare.add_column(column)
    counts: dict[str, dict[str, int]] = {}
    for a, s, st, n in repo.counts(run):
        if app is None or a == app:
            counts.setdefault(s, {}).setdefault(st, 0)
            counts[s][st] += n
    for s, by_status in sorted(counts.items()):
        total = sum(by_status.values())
        acc = [t.scores.total for t in repo.tasks(run, app, s, "accepted") if t.scores]
        compare.add_row(
            s, str(by_status.get("accepted", 0)), str(by_status.get("filtered", 0)), str(by_status.get("pending", 0)),
            f"{by_status.get('accepted', 0) / total:.0%}" if total else "",
            f"{sum(acc) / len(acc):.1f}" if acc else "",
        )  # fmt: skip
    print_table(compare)
    table = Table(title=f"{len(tasks)} task(s)")
    for column in ("id", "app", "strategy", "status", "reason", "scores c/c/r", "goal", "instruction"):
        table.add_column(column, no_wrap=column in ("id", "app"))
    for t in tasks:
        sc = t.scores
        table.add_row(
            t.id, t.app, t.strategy, t.status, t.reason,
            "" if sc is None else f"{sc.complexity}/{sc.clarity}/{sc.reasonableness}",
            t.goal.status, t.instruction,
        )  # fmt: skip
    print_table(table)


@tasks_app.command("show")
def tasks_show(
    ctx: typer.Context,
    task_id: Annotated[str, typer.Argument(help="a tasks.id")],
    as_json: Annotated[bool, typer.Option("--json")] = False,
) -> None:
    """One task whole: instruction, goal, scores, provenance and the context screens it came from."""
    from openmobile_core.store.memory import MemoryRepo

    settings = ctx_of(ctx).settings()
    store = run_store(settings, must_exist=True)
    task = TaskRepo(store).task(task_id)
    if task is None:
        raise fail(f"no task {task_id!r} in {settings.data_dir}", 2)
    data = _task_dict(task)
    memory = MemoryRepo(store)
    screens = task.provenance.get("screens", {})
    context = []
    for kind in ("current", "predecessors", "successors"):
        ids = screens.get(kind) or []
        for sid in [ids] if isinstance(ids, str) else ids:
            screen = memory.screen(sid) if sid else None
            labels = [f.label for f in memory.functionalities(task.run_id, task.app) if f.screen_id == sid]
            context.append({"role": kind, "screen_id": sid, "screenshot_sha": screen.screenshot_sha if screen else None,
                            "functionalities": labels})  # fmt: skip
    data["context_screens"] = context
    if as_json:
        typer.echo(json.dumps(data, indent=2))
        return
    console.print(f"[bold]task {task.id}[/bold] ({task.app}, {task.strategy}, {task.status}"
                  + (f": {task.reason}" if task.reason else "") + ")", highlight=False)  # fmt: skip
    console.print(
        f"\n[bold]instruction[/bold]\n  {task.instruction}\n\n[bold]reasoning[/bold]\n  {task.reasoning}"
    )
    goal = task.goal
    console.print(f"\n[bold]goal[/bold] ({goal.status}{': ' + goal.reason if goal.reason else ''})")
    for c in goal.checks:
        console.print(f"  {c.app} {c.name}{tuple(c.args)}", highlight=False)
    if goal.answer is not None:
        console.print(f"  expected answer: {goal.answer}")
    sc = data["scores"]
    console.print("\n[bold]scores[/bold] " + ("none yet" if sc is None else
                  f"complexity {sc['complexity']}, clarity {sc['clarity']}, reasonableness {sc['reasonableness']} "
                  f"(by {sc['producer']['model'] if sc['producer'] else 'unknown'}): {sc['reason']}"))  # fmt: skip
    made = task.producer
    console.print(f"\n[bold]provenance[/bold] generated by {made.backend} {made.model} ({made.prompt_id} "
                  f"v{made.prompt_version}, call {made.call_id}); seed {task.seed}; source {task.source_id}")  # fmt: skip
    for c in context:
        console.print(f"  {c['role']}: {c['screen_id']} — {'; '.join(c['functionalities'][:8])}")
    lt = task.provenance.get("functionalities", {}).get("long_term", [])
    console.print(f"  long-term memory: {len(lt)} functionalities")


def register(app: typer.Typer) -> None:
    @app.command()
    def synthesize(
        ctx: typer.Context,
        run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
        apps: Annotated[
            str | None, typer.Option(help="comma-separated packages (default: every app with a memory)")
        ] = None,
        strategy: Annotated[
            Strategy | None, typer.Option(help="memory (default) | coupled | reverse")
        ] = None,
        max_screens: Annotated[int | None, typer.Option(help="candidate sources per app", min=1)] = None,
    ) -> None:
        """Synthesize tasks from a run's memory: generate, give goals, score, filter (one shard per app)."""
        settings = ctx_of(ctx).settings()
        run = require_run(settings, run)
        wanted = [a.strip() for a in apps.split(",") if a.strip()] if apps else None
        summary = run_synthesize(
            settings,
            run,
            wanted,
            ctx_of(ctx).explicit_seed(),
            strategy.value if strategy else None,
            max_screens,
        )
        print_synthesis(settings, run)
        report(summary, "synthesize")

    app.add_typer(tasks_app, name="tasks")
