"""``openmobile analyze overlap|coverage|stats|removal`` and ``openmobile report``: the analyses and the
HTML report of a run, ad hoc (read-only work on one store: no shards, so no flow server is started;
``flows/analysis.py`` runs the same jobs inside the pipeline)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from openmobile_cli.context import console, ctx_of, fail, print_table, require_run, run_store
from openmobile_core.config import Settings
from openmobile_core.errors import OpenMobileError

analyze_app = typer.Typer(help="Analyses of a run: benchmark overlap, coverage, statistics, removal subsets.")

RunOpt = Annotated[str | None, typer.Option("--run", help="run name (default: the latest run)")]
BenchOpt = Annotated[
    Path | None,
    typer.Option("--benchmark", help="benchmark instructions (TSV/JSONL; default: AndroidWorld test)"),
]
OutOpt = Annotated[
    Path | None, typer.Option("--out", help="output directory (default: <data-dir>/analysis/<run>)")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="print the full result as JSON")]


def _out(settings: Settings, out: Path | None, name: str) -> Path:
    return out if out is not None else settings.data_dir / "analysis" / name


def _emit(data: dict[str, Any], paths: dict[str, Path], as_json: bool) -> None:
    if as_json:
        typer.echo(json.dumps({**data, "files": {k: str(v) for k, v in paths.items()}}, ensure_ascii=False))
        return
    table = Table(title="files")
    table.add_column("kind")
    table.add_column("path")
    for kind, path in paths.items():
        table.add_row(kind, str(path))
    print_table(table)


@analyze_app.command("overlap")
def overlap_cmd(
    ctx: typer.Context,
    run: RunOpt = None,
    instructions: Annotated[
        Path | None,
        typer.Option("--instructions", help="TSV ('instruction' column) or JSONL instead of a run"),
    ] = None,
    benchmark: BenchOpt = None,
    threshold: Annotated[
        float | None, typer.Option(help="cosine threshold (default analysis.overlap_threshold)")
    ] = None,
    out: OutOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Nearest benchmark instruction per synthetic one and back, the share above the threshold, the histogram."""
    from openmobile_core.analysis.jobs import benchmark_instructions, overlap_job, synthetic_instructions
    from tasks.runtime import embedder_for

    settings = ctx_of(ctx).settings()
    try:
        if instructions is None:
            run = require_run(settings, run)
        store = run_store(settings) if instructions is None else None
        synthetic = synthetic_instructions(store, run, instructions)
        bench = benchmark_instructions(settings.analysis, benchmark)
        result, paths = overlap_job(
            synthetic, bench, embedder_for(settings), settings.analysis,
            _out(settings, out, run or instructions.stem), threshold=threshold,
        )  # fmt: skip
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None
    if as_json:
        _emit(result.to_dict(), paths, True)
        return
    s = result.summary()
    console.print(
        f"{s['synthetic_count']} synthetic vs {s['benchmark_count']} benchmark instructions ({s['model']}): "
        f"{s['share_above']:.1%} above {s['threshold']:g}, mean {s['mean']:.3f}, "
        + ", ".join(f"{k} {v:.3f}" for k, v in s["quantiles"].items()),
        highlight=False,
    )
    table = Table(title="most similar benchmark instructions and their nearest synthetic one")
    for column in ("similarity", "benchmark", "nearest synthetic"):
        table.add_column(column)
    for p in sorted(result.benchmark_nearest, key=lambda p: -p.similarity)[:10]:
        table.add_row(f"{p.similarity:.3f}", p.query, p.nearest)
    print_table(table)
    _emit({}, paths, False)


@analyze_app.command("coverage")
def coverage_cmd(
    ctx: typer.Context,
    run: RunOpt = None,
    instructions: Annotated[
        Path | None, typer.Option("--instructions", help="TSV/JSONL instead of a run")
    ] = None,
    benchmark: BenchOpt = None,
    out: OutOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Benchmark functionalities covered as the number of synthetic instructions grows, per strategy and app."""
    from openmobile_core.analysis.jobs import benchmark_instructions, coverage_job, synthetic_instructions
    from tasks.runtime import client_for, embedder_for

    settings = ctx_of(ctx).settings()
    try:
        if instructions is None:
            run = require_run(settings, run)
        store = run_store(settings) if instructions is None else None
        synthetic = synthetic_instructions(store, run, instructions)
        bench = benchmark_instructions(settings.analysis, benchmark)
        client = client_for(settings).bind(run_id=run, shard_id="analyze:coverage")
        result, paths = coverage_job(
            synthetic, bench, client, embedder_for(settings), settings.analysis,
            _out(settings, out, run or instructions.stem), seed=settings.seed,
        )  # fmt: skip
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None
    if as_json:
        _emit(result.to_dict(), paths, True)
        return
    console.print(
        f"{len(result.benchmark_functionalities)} benchmark functionalities (decomposer {result.decomposer}); "
        f"covered {len(result.covered)} at cosine ≥ {result.threshold:g}",
        highlight=False,
    )
    table = Table(title="coverage by all synthetic instructions")
    table.add_column("curve")
    table.add_column("covered")
    for label, share in result.final.items():
        table.add_row(label, f"{share:.1%}")
    print_table(table)
    _emit({}, paths, False)


@analyze_app.command("stats")
def stats_cmd(ctx: typer.Context, run: RunOpt = None, out: OutOpt = None, as_json: JsonOpt = False) -> None:
    """Dataset statistics of a run next to the paper's (instructions, steps, lengths, reasoning, ER, cost)."""
    from openmobile_core.analysis.jobs import stats_job

    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    try:
        result, paths = stats_job(run_store(settings), run, _out(settings, out, run))
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None
    if as_json:
        _emit(result.to_dict(), paths, True)
        return
    table = Table(title=f"dataset statistics of run {run}")
    for column in ("statistic", "this run", "paper"):
        table.add_column(column)
    data = result.to_dict()
    for key in ("instructions", "trajectories", "kept_trajectories", "steps", "samples", "steps_per_trajectory",
                "reasoning_words_per_step", "apps", "functionalities", "functionalities_touched",
                "cost_per_accepted_task", "cost_per_kept_step"):  # fmt: skip
        value = data[key]
        table.add_row(key, "—" if value is None else f"{value:g}" if isinstance(value, float) else str(value),
                      str(result.paper.get(key, "")))  # fmt: skip
    for group in ("error_recoveries_per_trajectory", "interventions_per_trajectory", "success_by_strategy"):
        for k, v in data[group].items():
            table.add_row(f"{group} [{k}]", f"{v:g}", "")
    for k, v in data["success_by_source"].items():
        rate = v["success_rate"]
        table.add_row(f"success by {k}", "—" if rate is None else f"{rate:.1%} of {v['known']}", "")
    print_table(table)
    _emit({}, paths, False)


@analyze_app.command("removal")
def removal_cmd(
    ctx: typer.Context,
    run: RunOpt = None,
    export: Annotated[
        Path | None, typer.Option("--export", help="a LLaMA-Factory export (default: <data-dir>/export)")
    ] = None,
    benchmark: BenchOpt = None,
    out: OutOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """LLaMA-Factory datasets with the top k% benchmark-similar instructions removed, and random removals."""
    from openmobile_core.analysis.jobs import benchmark_instructions, removal_job
    from tasks.runtime import embedder_for

    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    source = export if export is not None else settings.data_dir / "export"
    target = out if out is not None else settings.data_dir / "analysis" / run / "removal"
    try:
        subsets = removal_job(
            source, benchmark_instructions(settings.analysis, benchmark), embedder_for(settings),
            settings.analysis, target, seed=settings.seed, dataset_name=settings.export.dataset_name,
        )  # fmt: skip
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None
    rows = [{"name": s.name, "kind": s.kind, "percent": s.percent, "instructions": s.instructions,
             "samples": s.samples, "file": s.file_name, "removed": list(s.removed)} for s in subsets]  # fmt: skip
    if as_json:
        typer.echo(json.dumps({"out": str(target), "subsets": rows}, ensure_ascii=False))
        return
    table = Table(title=f"removal subsets in {target} (dataset_info.json lists them)")
    for column in ("dataset", "removed", "instructions", "samples"):
        table.add_column(column)
    for r in rows:
        table.add_row(r["file"], f"{len(r['removed'])} ({r['kind']} {r['percent']}%)", str(r["instructions"]),
                      str(r["samples"]))  # fmt: skip
    print_table(table)


def register(app: typer.Typer) -> None:
    app.add_typer(analyze_app, name="analyze")

    @app.command("report")
    def report_cmd(
        ctx: typer.Context,
        run: RunOpt = None,
        out: Annotated[
            Path | None, typer.Option("--out", help="site directory (default: <data-dir>/report/<run>)")
        ] = None,
        analysis: Annotated[
            Path | None,
            typer.Option(
                "--analysis", help="analysis output to include (default: <data-dir>/analysis/<run>)"
            ),
        ] = None,
    ) -> None:
        """Write the static HTML report of a run (open index.html from disk; no server, no CDN)."""
        from openmobile_core.report.site import write_report

        settings = ctx_of(ctx).settings()
        run = require_run(settings, run)
        target = out if out is not None else settings.data_dir / "report" / run
        try:
            summary = write_report(
                run_store(settings), run, target,
                analysis_dir=analysis if analysis is not None else settings.data_dir / "analysis" / run,
                page_size=settings.analysis.report_page_size,
            )  # fmt: skip
        except OpenMobileError as exc:
            raise fail(exc, 1 if exc.transient else 2) from None
        console.print(
            f"report of run {run}: {summary.pages} pages, {summary.images} images → {target / 'index.html'}",
            highlight=False,
        )
