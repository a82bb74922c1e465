"""``openmobile run``: the main job on the configured devices (the simulated phone by default)."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.table import Table

from openmobile_cli.commands_memory import print_quality, quality_rows
from openmobile_cli.commands_rollout import print_strategy_table
from openmobile_cli.commands_synthesize import print_synthesis
from openmobile_cli.context import console, ctx_of, fail, print_table, run_store
from openmobile_cli.progress import follow
from openmobile_cli.summaries import report
from openmobile_core.config import ROLES, Settings
from openmobile_core.errors import ConfigError, OpenMobileError
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.store.records.rollout import STRATEGIES

# Tasks per app that `openmobile run` rolls out: enough for the strategy table, small enough that
# `make run` stays a demo (docs/rollout.md).
ROLLOUT_LIMIT = 1


def register(app: typer.Typer) -> None:
    @app.command()
    def run(
        ctx: typer.Context,
        run: Annotated[str, typer.Option(help="run name")] = "demo",
        sessions: Annotated[int, typer.Option(help="exploration sessions per app")] = 2,
        devices: Annotated[str | None, typer.Option(help="device pool spec")] = None,
        rollout_limit: Annotated[
            int, typer.Option(help="accepted tasks per app rolled out", min=1)
        ] = ROLLOUT_LIMIT,
        apps: Annotated[
            str, typer.Option(help="'all' or comma-separated packages (default: every app of the pool)")
        ] = "all",
        strategy: Annotated[
            str,
            typer.Option(
                help="rollout strategy: expert | self_evolution | random_switch | error_intervention"
            ),
        ] = "error_intervention",
    ) -> None:
        """The pipeline stages that exist so far, end to end, on a small budget: explore every app of the
        simulated phone, build its environment memory, synthesize tasks from it and roll the first
        accepted tasks of each app out with error-intervention switching, export them as a LLaMA-Factory
        dataset, analyse the run and write its HTML report, with offline models (no emulator, no API
        key)."""
        from flows.explore import plan_explore
        from flows.pipeline import PipelineFailed, PipelineParams, StageBudgets, pipeline_flow

        context = ctx_of(ctx)
        settings = context.settings(**{"devices.spec": devices, "explore.sessions_per_app": sessions})
        seed = context.explicit_seed()
        try:
            plan = plan_explore(settings, run, apps, seed)
            if strategy not in STRATEGIES:
                raise ConfigError(
                    f"unknown rollout strategy {strategy!r}; strategies are {', '.join(STRATEGIES)}"
                )
            store = run_store(settings)
            console.print(
                f"[bold]OpenMobile Factory[/bold] run [cyan]{run}[/cyan]: exploring {len(plan.labels)} apps × "
                f"{sessions} sessions × {settings.explore.steps} steps on {settings.devices.spec} "
                f"(models: {_models(settings)}), then building its memory, synthesizing tasks and rolling "
                f"out the first {rollout_limit} accepted task(s) per app ({strategy}), then exporting, "
                "analysing and reporting the run"
            )
            sessions_done = lambda: store.count("sessions", "run_id = ?", [run])  # noqa: E731
            with follow(
                f"run {run}: explore (then memory, synthesize, rollout, export, analyze, report)",
                plan.sessions,
                sessions_done,
            ):
                params = PipelineParams(
                    run=run,
                    apps=list(plan.labels),
                    seed=seed,
                    strategy=strategy,
                    budgets=StageBudgets(sessions_per_app=sessions, rollout_limit=rollout_limit),
                )
                summaries = pipeline_flow(params=params, config=settings.model_dump(mode="json"))
            failed: PipelineFailed | None = None
        except PipelineFailed as exc:
            summaries, failed = exc.summaries, exc
        except OpenMobileError as exc:
            raise fail(exc, 1 if exc.transient else 2) from None
        _print_summaries(settings, store, run, summaries)
        if failed is not None:
            print_failures(failed)
            raise typer.Exit(1)


def print_failures(failed) -> None:
    """The table of what failed in a pipeline run, and how to re-run only that."""
    table = Table(title=f"failed in run {failed.run}")
    for column in ("stage", "shard", "error"):
        table.add_column(column, no_wrap=column != "error")
    for f in failed.failures:
        table.add_row(f["stage"], f["shard"], f["error"][:300])
    print_table(table)
    console.print(
        f"the other apps completed; `openmobile rerun --failed --run {failed.run}` re-runs only these, "
        "then `openmobile run` again continues the later stages"
    )


def _print_summaries(settings: Settings, store, run: str, summaries: dict) -> None:
    """What each stage that ran recorded (the stages absent from ``summaries`` are skipped)."""
    if "explore" not in summaries:
        return

    table = Table(title=f"exploration of run {run}")
    table.add_column("app", no_wrap=True)
    for column in ("sessions", "screens seen", "transitions", "distinct elements", "true states"):
        table.add_column(column)
    for row in ExplorationRepo(store).app_summary(run):
        table.add_row(
            row["app"],
            str(row["sessions"]),
            str(row["observations"]),
            str(row["transitions"]),
            str(row["distinct_elements"]),
            str(row["gt_states"]),
        )
    print_table(table)
    report(summaries["explore"], "explore", exit_on_failure=False)
    if "memory" not in summaries:
        return
    console.print("\n[bold]memory[/bold]: dedup screens by pHash, annotate functionalities, embed, index")
    print_quality(quality_rows(settings, run), run)
    repo = MemoryRepo(store)
    console.print(
        f"{len(repo.screens(run))} unique screens with {len(repo.functionalities(run))} "
        "functionalities; purity = share of a cluster's screens that are truly the same state"
    )
    console.print(
        f"data: {settings.db_path} (DuckDB) and {settings.data_dir / 'blobs'} (screenshots)\n"
        f"next: `openmobile status --run {run}`, `openmobile memory report --run {run}`, "
        "`openmobile memory show SCREEN_ID`; docs/explore.md and docs/memory.md explain the tables"
    )
    report(summaries["memory"], "memory", exit_on_failure=False)
    if "synthesize" in summaries:
        console.print(
            "\n[bold]synthesize[/bold]: tasks from the memory (screen + short/long-term memory), "
            "scored, deduplicated and capped per app"
        )
        print_synthesis(settings, run)
        console.print(
            f"next: `openmobile tasks --run {run}`, `openmobile tasks show TASK_ID`; docs/synthesis.md"
        )
        report(summaries["synthesize"], "synthesize", exit_on_failure=False)
    if "rollout" in summaries:
        rolled = summaries["rollout"]
        console.print(
            f"\n[bold]rollout[/bold]: {len(rolled['task_ids'])} accepted task(s) played under "
            f"{rolled['strategy']} (learner {_seat(settings, 'learner')}, expert {_seat(settings, 'expert')}, "
            f"monitor {_seat(settings, 'monitor')}); outcomes verified against the phone's final state"
        )
        print_strategy_table(settings, run, rolled["task_ids"])
        console.print(
            f"next: `openmobile trajectories --run {run}`, `openmobile trajectories show ID`, "
            f"`openmobile rollout --run {run} --strategy expert`; docs/rollout.md"
        )
        report(rolled, rolled["stage"], exit_on_failure=False)
    if "export" in summaries:
        exported = summaries["export"]
        console.print(
            f"\n[bold]export[/bold]: {exported['samples']} LLaMA-Factory samples (one per expert step, "
            f"history kept) from {exported['trajectories']} trajectories in {exported['out']}\n"
            f"train: LLaMA-Factory with dataset_dir: {exported['out']}, dataset: "
            f"{settings.export.dataset_name}_train, template: qwen3_vl_nothink (docs/export.md has the full "
            "command); other formats: `openmobile export --run "
            f"{run} --format jsonl|parquet|official --out DIR`",
            highlight=False,
        )
    if "report" in summaries:
        analysed = summaries["analyze"]
        overlap = analysed.get("overlap") or {}
        stats = analysed.get("stats") or {}
        console.print(
            f"\n[bold]analyze[/bold]: {stats.get('instructions', 0)} instructions, "
            f"{stats.get('trajectories', 0)} trajectories, {stats.get('steps', 0)} steps; "
            f"{overlap.get('share_above', 0.0):.1%} of the instructions above "
            f"{overlap.get('threshold', 0.7):g} similarity to AndroidWorld's test set "
            f"(paper: 3.5%); outputs in {analysed['out']}\n"
            f"report: open {summaries['report']['index']} in a browser (docs/report.md)",
            highlight=False,
        )


def _models(settings: Settings) -> str:
    used = {settings.models.role(r).model for r in ROLES}
    return "offline backend" if used == {"offline"} else ", ".join(sorted(used))


def _seat(settings: Settings, role: str) -> str:
    """The model of a rollout seat, the offline implementation's name when it is offline."""
    model = settings.models.role(role).model
    offline = {"expert": "offline:planner", "learner": "offline:noisy", "monitor": "offline"}
    return offline[role] if model == "offline" else model
