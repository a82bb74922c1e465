"""``openmobile rollout`` (accepted tasks → trajectories under one strategy) and ``openmobile
trajectories`` (list a run's trajectories with the strategy table, or show one step by step)."""

from __future__ import annotations

import json
from dataclasses import asdict
from enum import StrEnum
from typing import Annotated, Any

import typer
from rich.table import Table

from openmobile_cli.context import console, ctx_of, fail, print_table, require_run, run_store
from openmobile_cli.progress import follow
from openmobile_cli.summaries import report
from openmobile_core.config import Settings
from openmobile_core.errors import OpenMobileError
from openmobile_core.rollout.summary import strategy_table
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import StepRecord, TrajectoryRecord
from openmobile_core.store.rollout import TrajectoryRepo


class Strategy(StrEnum):
    expert = "expert"
    self_evolution = "self_evolution"
    random_switch = "random_switch"
    error_intervention = "error_intervention"


trajectories_app = typer.Typer(
    help="Rolled-out trajectories: list them per strategy, or show one step by step."
)


def print_strategy_table(settings: Settings, run: str, task_ids: list[str] | None = None) -> None:
    """The strategy table (one row per strategy and round) over ``task_ids`` (default: every task)."""
    rows = strategy_table(TrajectoryRepo(run_store(settings)), run, task_ids)
    if not rows:
        console.print(f"run {run} has no trajectories yet: run `openmobile rollout --run {run}`")
        return
    scope = f"the {len(set(task_ids))} task(s) just rolled out" if task_ids is not None else "every task"
    table = Table(title=f"strategies of run {run} over {scope}")
    for column in ("strategy", "round", "trajectories", "failed", "success", "verified", "judge",
                   "claimed", "ER/traj", "steps/traj", "interventions/traj", "cost"):  # fmt: skip
        table.add_column(column, no_wrap=column == "strategy")
    for r in rows:
        sources = ",".join(r.get("success_sources") or ())
        table.add_row(
            r["strategy"], str(r["round"]), str(r["trajectories"]), str(r["failed"]),
            f"{_pct(r['success_rate'])}" + (f" ({sources})" if sources else ""),
            _pct(r["verified_success_rate"]), _pct(r["judge_success_rate"]), _pct(r["claimed_success_rate"]),
            f"{r['er_per_trajectory']:.2f}", f"{r['steps_per_trajectory']:.1f}",
            f"{r['interventions_per_trajectory']:.2f}", _cost(r["cost"]),
        )  # fmt: skip
    print_table(table)


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{value:.0%}"


def _cost(value: float | None) -> str:
    """Unknown when some call's price was: a partial sum would read as the whole cost."""
    return "unknown" if value is None else f"{value:.4f}"


def run_rollout(
    settings: Settings,
    run: str,
    *,
    strategy: str | None,
    round: int | None,
    devices: str | None,
    apps: list[str] | None,
    limit: int | None,
    seed: int | None,
) -> dict[str, Any]:
    from flows.rollout import plan_rollout, rollout_flow
    from flows.sharding import summary_of

    try:
        # An unknown app, a run without accepted tasks, a stray --round or a conflicting seed fails here.
        plan = plan_rollout(
            settings, run, strategy=strategy, round=round, devices=devices, apps=apps, limit=limit, seed=seed
        )
        cfg = plan.settings.rollout
        ids = set(plan.task_ids)
        repo = TrajectoryRepo(run_store(settings))

        def played() -> int:
            return sum(
                t.task_id in ids for t in repo.trajectories(run, strategy=cfg.strategy, round=cfg.round)
            )

        console.print(
            f"rollout run [cyan]{run}[/cyan]: {plan.total} task(s) under {cfg.strategy}"
            + (f" round {cfg.round}" if cfg.strategy == "self_evolution" else "")
            + f" on {plan.settings.devices.spec}; {len(plan.shards.skipped)} shard(s) done earlier"
        )
        with follow(f"rollout {cfg.strategy}: trajectories", plan.total, played):
            return summary_of(
                lambda: rollout_flow(
                    run=run,
                    strategy=strategy,
                    round=round,
                    apps=apps,
                    limit=limit,
                    devices=devices,
                    seed=seed,
                    config=settings.model_dump(mode="json"),
                )
            )
    except OpenMobileError as exc:
        raise fail(exc, 1 if exc.transient else 2) from None


def _producer(p: Producer | None) -> dict[str, Any] | None:
    return None if p is None else asdict(p)


def trajectory_dict(t: TrajectoryRecord) -> dict[str, Any]:
    data = asdict(t)
    data["judge_producer"] = _producer(t.judge_producer)
    return data


def step_dict(s: StepRecord) -> dict[str, Any]:
    m = s.monitor
    return {
        "id": s.id,
        "index": s.index,
        "actor": s.actor,
        "action": s.action.arguments(),
        "thought": s.thought,
        "summary": s.summary,
        "other_action": s.other_action.arguments() if s.other_action is not None else None,
        "monitor": None
        if m is None
        else {
            "deviated": m.deviated,
            "reason": m.reason,
            "summary": m.summary,
            "producer": _producer(m.producer),
        },
        "intervention": s.intervention,
        "error_recovery": s.error_recovery,
        "distance": s.distance,
        "state_id": s.state_id,
        "screenshot_sha": s.screenshot_sha,
        "producer": _producer(s.producer),
        "call_ids": list(s.call_ids),
        "latency_s": s.latency_s,
        "cost": s.cost,
        "rewritten_thought": s.rewritten_thought,
        "rewritten_conclusion": s.rewritten_conclusion,
        "rewrite_producer": _producer(s.rewrite_producer),
    }


def _yes(value: bool | None) -> str:
    return "" if value is None else ("yes" if value else "no")


@trajectories_app.callback(invoke_without_command=True)
def trajectories_list(
    ctx: typer.Context,
    run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
    strategy: Annotated[Strategy | None, typer.Option(help="only this strategy")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="one JSON array")] = False,
) -> None:
    """A run's trajectories (outcome, ER, steps, cost) and the strategy table."""
    if ctx.invoked_subcommand is not None:
        return
    settings = ctx_of(ctx).settings()
    run = require_run(settings, run)
    trajs = TrajectoryRepo(run_store(settings)).trajectories(
        run, strategy=strategy.value if strategy else None
    )
    if as_json:
        typer.echo(json.dumps([trajectory_dict(t) for t in trajs]))
        return
    if not trajs:
        console.print(f"run {run} has no trajectories yet: run `openmobile rollout --run {run}`")
        return
    print_strategy_table(settings, run, sorted({t.task_id for t in trajs}) if strategy else None)
    table = Table(title=f"{len(trajs)} trajectory(ies) of run {run}")
    columns = ("id", "app", "strategy", "round", "status", "success", "verified", "claimed", "judge",
               "steps", "ER", "interventions", "end", "instruction")  # fmt: skip
    for column in columns:
        table.add_column(column, no_wrap=column in ("id", "app"))
    for t in trajs:
        table.add_row(
            t.id, t.app, t.strategy, str(t.round), t.status,
            f"{_yes(t.success)} ({t.success_source})" if t.success_source else _yes(t.success),
            _yes(t.verified_success), _yes(t.agent_claimed_success), _yes(t.judge_success),
            str(t.steps), str(t.error_recoveries), str(t.interventions), t.end_reason, t.instruction,
        )  # fmt: skip
    print_table(table)


@trajectories_app.command("show")
def trajectories_show(
    ctx: typer.Context,
    trajectory_id: Annotated[str, typer.Argument(help="a trajectories.id")],
    as_json: Annotated[bool, typer.Option("--json")] = False,
) -> None:
    """One trajectory whole: its outcome, then every step (actor, action, monitor verdict and reason,
    intervention, error recovery, distance to the goal)."""
    settings = ctx_of(ctx).settings()
    repo = TrajectoryRepo(run_store(settings, must_exist=True))
    t = repo.trajectory(trajectory_id)
    if t is None:
        raise fail(f"no trajectory {trajectory_id!r} in {settings.data_dir}", 2)
    steps = repo.steps(t.id)
    if as_json:
        typer.echo(
            json.dumps({**trajectory_dict(t), "step_records": [step_dict(s) for s in steps]}, indent=2)
        )
        return
    console.print(
        f"[bold]trajectory {t.id}[/bold] ({t.app}, {t.strategy} round {t.round}, {t.status})\n"
        f"  task {t.task_id}: {t.instruction}",
        highlight=False,
    )
    console.print(
        f"  ended: {t.end_reason} after {t.steps} step(s) ({t.expert_steps} expert, {t.learner_steps} learner); "
        f"{t.interventions} intervention(s), {t.error_recoveries} error recovery(ies)\n"
        f"  success: {_yes(t.success)} (source {t.success_source}); verified by checks {_yes(t.verified_success)}, "
        f"agent claimed {_yes(t.agent_claimed_success)}, judge {_yes(t.judge_success)}"
        + (f"; answer {t.answer!r}" if t.answer is not None else "")
        + f"\n  expert {t.expert_model}, learner {t.learner_model or '-'}; cost {_cost(t.cost)}, "
        f"{t.attempts} attempt(s)" + (f"\n  error: {t.error}" if t.error else ""),
        highlight=False,
    )
    table = Table(title=f"{len(steps)} step(s)")
    for column in ("#", "actor", "action", "monitor", "intervention", "ER", "distance", "thought"):
        table.add_column(column, no_wrap=column in ("#", "actor"))
    for s in steps:
        m = s.monitor
        verdict = "" if m is None else f"{'deviated' if m.deviated else 'ok'}: {m.reason}"
        table.add_row(
            str(s.index), s.actor, s.action.to_json(), verdict, "yes" if s.intervention else "",
            "ER" if s.error_recovery else "", "" if s.distance is None else str(s.distance), s.thought,
        )  # fmt: skip
    print_table(table)


def register(app: typer.Typer) -> None:
    @app.command()
    def rollout(
        ctx: typer.Context,
        run: Annotated[str | None, typer.Option(help="run name (default: the latest run)")] = None,
        strategy: Annotated[
            Strategy | None, typer.Option(help="expert | self_evolution | random_switch | error_intervention")
        ] = None,
        round: Annotated[int | None, typer.Option("--round", help="self_evolution round", min=0)] = None,
        devices: Annotated[str | None, typer.Option(help="device pool: sim:N, adb:SERIAL,…")] = None,
        apps: Annotated[
            str | None, typer.Option(help="comma-separated packages (default: every app with accepted tasks)")
        ] = None,
        limit: Annotated[int | None, typer.Option(help="the first N accepted tasks per app", min=1)] = None,
    ) -> None:
        """Roll out a run's accepted tasks under one strategy (one shard per app or slice of tasks)."""
        settings = ctx_of(ctx).settings()
        run = require_run(settings, run)
        wanted = [a.strip() for a in apps.split(",") if a.strip()] if apps else None
        summary = run_rollout(
            settings,
            run,
            strategy=strategy.value if strategy else None,
            round=round,
            devices=devices,
            apps=wanted,
            limit=limit,
            seed=ctx_of(ctx).explicit_seed(),
        )
        print_strategy_table(settings, run, summary["task_ids"])
        console.print(
            f"next: `openmobile trajectories --run {run}`, `openmobile trajectories show ID`; docs/rollout.md"
        )
        report(summary, summary["stage"])

    app.add_typer(trajectories_app, name="trajectories")
