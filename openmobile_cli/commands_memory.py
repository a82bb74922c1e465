"""``openmobile memory``: build the environment memory of a run, report its quality, export and inspect it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from openmobile_cli.context import console, ctx_of, fail, print_table, require_run, run_store
from openmobile_cli.summaries import report
from openmobile_core.config import Settings
from openmobile_core.errors import OpenMobileError
from openmobile_core.store.runs import RunRepo

memory_app = typer.Typer(help="The global environment memory: unique screens, graph, functionalities, index.")


def run_memory(
    settings: Settings,
    run: str,
    apps: list[str] | None = None,
    seed: int | None = None,
    reannotate: bool = False,
) -> dict:
    from flows.entry import run_settings
    from flows.memory import memory_flow, memory_targets
    from flows.sharding import summary_of

    try:
        # A conflicting seed or an app the run never explored fails before the flow.
        memory_targets(run_settings(settings, run, seed, must_exist=True), run, apps)
        with console.status(f"building memory of run {run} (dedup, annotation, embeddings, index)"):
            return summary_of(
                lambda: memory_flow(
                    run=run,
                    apps=apps,
                    seed=seed,
                    config=settings.model_dump(mode="json"),
                    reannotate=reannotate,
                )
            )
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None


def quality_rows(settings: Settings, run: str) -> list[dict]:
    by_app: dict[str, dict] = {}
    for m in RunRepo(run_store(settings)).metrics(run, stage="memory"):
        by_app.setdefault(m["app"], {"app": m["app"]})[m["name"]] = m["value"]
    return [by_app[a] for a in sorted(by_app)]


def print_quality(rows: list[dict], run: str) -> None:
    table = Table(title=f"memory of run {run}: dedup quality against the simulator's ground truth")
    table.add_column("app", no_wrap=True)
    for column in ("seen", "clusters", "states", "purity", "ARI"):
        table.add_column(column, justify="right")
    for r in rows:

        def num(key: str, fmt: str = "{:.0f}", r: dict = r) -> str:
            return fmt.format(r[key]) if r.get(key) is not None else ""

        table.add_row(
            r["app"],
            num("observations"),
            num("clusters"),
            num("true_states"),
            num("purity", "{:.3f}"),
            num("ari", "{:.3f}"),
        )
    print_table(table)


@memory_app.callback(invoke_without_command=True)
def memory(
    ctx: typer.Context,
    run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
    apps: Annotated[
        str | None, typer.Option(help="comma-separated packages (default: every explored app)")
    ] = None,
    reannotate: Annotated[
        bool,
        typer.Option(
            "--reannotate",
            help="annotate every screen again, asking the model past the response cache (screens "
            "annotated by another model or the offline annotator are re-annotated without it)",
        ),
    ] = False,
) -> None:
    """Build the memory of a run: per app, dedup screens, annotate functionalities, embed, index."""
    if ctx.invoked_subcommand is not None:
        return
    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    wanted = [a.strip() for a in apps.split(",") if a.strip()] if apps else None
    summary = run_memory(settings, run, wanted, ctx_of(ctx).explicit_seed(), reannotate)
    print_quality(quality_rows(settings, run), run)
    report(summary, "memory")


@memory_app.command("report")
def memory_report(
    ctx: typer.Context,
    run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
    as_json: Annotated[bool, typer.Option("--json")] = False,
) -> None:
    """Dedup quality per app: clusters against true states, purity, adjusted Rand index."""
    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    rows = quality_rows(settings, run)
    if as_json:
        typer.echo(json.dumps(rows))
    elif not rows:
        console.print(f"run {run} has no memory yet: run `openmobile memory --run {run}`")
    else:
        print_quality(rows, run)


@memory_app.command("graph")
def memory_graph(
    ctx: typer.Context,
    app: Annotated[str, typer.Option(help="app package")],
    out: Annotated[Path, typer.Option(help="GraphML file to write")],
    run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
) -> None:
    """Export one app's transition graph (unique screens, transition counts) as GraphML."""
    from openmobile_core.memory.build import write_app_graphml

    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    path = write_app_graphml(run_store(settings), run, app, out)
    console.print(f"wrote {path}")


@memory_app.command("show")
def memory_show(
    ctx: typer.Context,
    screen_id: Annotated[str, typer.Argument(help="a screens.id")],
    as_json: Annotated[bool, typer.Option("--json")] = False,
) -> None:
    """A screen's full synthesis context: its functionalities, short-term and long-term memory."""
    from openmobile_core.memory.stage import screen_context

    settings = ctx_of(ctx).settings()
    c = screen_context(run_store(settings, must_exist=True), screen_id, settings.memory)

    def producer(p) -> dict | None:
        if p is None:
            return None
        return {
            "backend": p.backend,
            "model": p.model,
            "prompt_version": p.prompt_version,
            "call_id": p.call_id,
        }

    def funcs(items) -> list[dict]:
        return [
            {"type": f.type, "label": f.label, "description": f.description, "producer": producer(f.producer)}
            for f in items
        ]

    data = {
        "screen": {
            "id": c.screen.id,
            "app": c.screen.app,
            "screenshot_sha": c.screen.screenshot_sha,
            "members": c.screen.member_count,
            "annotation_producer": producer(c.screen.annotation_producer),
        },
        "functionalities": funcs(c.functionalities),
        "predecessors": [
            {
                "screen_id": n.screen_id,
                "screenshot_sha": n.screen.screenshot_sha,
                "transitions": n.transition_count,
                "functionalities": funcs(n.functionalities),
            }
            for n in c.short_term.predecessors
        ],
        "successors": [
            {
                "screen_id": n.screen_id,
                "screenshot_sha": n.screen.screenshot_sha,
                "transitions": n.transition_count,
                "functionalities": funcs(n.functionalities),
            }
            for n in c.short_term.successors
        ],
        "long_term": [{"score": round(r.score, 4), **funcs([r.functionality])[0]} for r in c.long_term],
    }
    if as_json:
        typer.echo(json.dumps(data, indent=2))
        return
    made = c.screen.annotation_producer
    by = "not annotated" if made is None else f"annotated by {made.backend} {made.model}"
    console.print(
        f"[bold]screen {c.screen.id}[/bold] ({c.screen.app}, {c.screen.member_count} member(s), "
        f"blob {c.screen.screenshot_sha[:12]}…, {by})"
    )
    for title, items in (("functionalities", data["functionalities"]),):
        console.print(f"\n[bold]{title}[/bold]")
        for f in items:
            origin = f" ({f['producer']['backend']})" if f["producer"] else " (producer unknown)"
            console.print(f"  [{f['type']}] {f['label']}{origin}: {f['description']}")
    for kind in ("predecessors", "successors"):
        console.print(f"\n[bold]{kind}[/bold] (short-term memory)")
        for n in data[kind]:
            console.print(
                f"  {n['screen_id']} ×{n['transitions']}: "
                + "; ".join(f["label"] for f in n["functionalities"][:8])
            )
    console.print(f"\n[bold]long-term memory[/bold] ({len(data['long_term'])} related functionalities)")
    for r in data["long_term"]:
        origin = f" ({r['producer']['backend']})" if r["producer"] else " (producer unknown)"
        console.print(f"  {r['score']:.3f} {r['label']}{origin}: {r['description']}")


def register(app: typer.Typer) -> None:
    app.add_typer(memory_app, name="memory")
