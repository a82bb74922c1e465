"""The pipeline flow: explore → memory → synthesize → rollout → export (→ analyze → report), each
stage a subflow that skips the shards it has done, under one parameter model.

A stage whose shards partly failed lets the later stages run for the apps that succeeded; the
flow run then ends ``Failed`` with a table of what failed (``PipelineFailed``), so one bad app never
blocks the rest and nothing is silently dropped. What ``openmobile run`` and the ``pipeline``
deployment run; a retry of a failed pipeline run (the UI's "Retry") re-runs only the failed shards.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

from prefect import flow, get_run_logger
from prefect.artifacts import create_markdown_artifact, create_table_artifact
from pydantic import BaseModel, ConfigDict, Field, field_validator

from flows.analysis import analysis_flow, report_flow
from flows.entry import flow_settings
from flows.explore import explore_flow
from flows.export import default_out, export_flow
from flows.memory import memory_flow
from flows.naming import flow_run_namer, stage_tags, tag_flow_run
from flows.rollout import accepted_tasks, rollout_flow
from flows.sharding import artifact_key, split_shard_name, summary_of
from flows.synthesize import synthesize_flow
from openmobile_core.config import check_package, check_run_name
from openmobile_core.errors import ConfigError, OpenMobileError

# Stage families with shards, in pipeline order (rollout's stages are ``rollout.<strategy>[.r<round>]``).
STAGES = ("explore", "memory", "synthesize", "rollout")
# Every step of the pipeline, in order (the ones after rollout have no shards).
STEPS = (*STAGES, "export", "analyze", "report")

_FROZEN = ConfigDict(frozen=True, extra="forbid")


class StageSwitches(BaseModel):
    """Which stages the pipeline runs; a stage switched off uses what the run already holds."""

    model_config = _FROZEN
    explore: bool = True
    memory: bool = True
    synthesize: bool = True
    rollout: bool = True
    export: bool = True
    analyze: bool = Field(default=True, description="the analyses and the HTML report")


class StageBudgets(BaseModel):
    """Per-stage budgets; None keeps the configuration's value."""

    model_config = _FROZEN
    sessions_per_app: int | None = Field(default=None, ge=1, description="exploration sessions per app")
    steps: int | None = Field(default=None, ge=1, description="steps per exploration session")
    max_screens_per_app: int | None = Field(default=None, ge=1, description="synthesis sources per app")
    rollout_limit: int | None = Field(
        default=None, ge=1, description="accepted tasks per app rolled out (None: all)"
    )


class PipelineParams(BaseModel):
    """The pipeline's one parameter (a form in the Prefect UI's "Run")."""

    model_config = _FROZEN
    run: str = Field(default="nightly", description="run id: letters, digits, '_', '-', '.' (max 64)")
    apps: list[str] | None = Field(default=None, description="packages (None: explore.apps)")
    devices: str | None = Field(default=None, description="device pool spec: sim:N | adb:SERIAL,… | adb:auto")
    strategy: Literal["expert", "self_evolution", "random_switch", "error_intervention"] = (
        "error_intervention"
    )
    stages: StageSwitches = StageSwitches()
    budgets: StageBudgets = StageBudgets()
    export_format: Literal["llamafactory", "jsonl", "parquet", "official"] = "llamafactory"
    seed: int | None = Field(default=None, description="seed of a new run (an existing run keeps its own)")

    # The CLI's rules (openmobile_core.config), as validation errors of the form in the Prefect UI.
    @field_validator("run")
    @classmethod
    def _run_name(cls, value: str) -> str:
        try:
            return check_run_name(value)
        except ConfigError as exc:
            raise ValueError(str(exc)) from None

    @field_validator("apps")
    @classmethod
    def _packages(cls, value: list[str] | None) -> list[str] | None:
        try:
            return None if value is None else [check_package(a) for a in value]
        except ConfigError as exc:
            raise ValueError(str(exc)) from None


class PipelineFailed(OpenMobileError):
    """Some shards (or a stage after rollout) failed; the rest of the pipeline ran. Carries what ran
    (``summaries``) and what failed (``failures``: stage, shard, app, error rows)."""

    transient = False

    def __init__(self, run: str, failures: list[dict[str, str]], summaries: dict[str, Any]) -> None:
        self.run = run
        self.failures = failures
        self.summaries = summaries
        lines = [f"  {f['stage']} {f['shard']}: {f['error'][:300]}" for f in failures]
        super().__init__(
            f"pipeline run {run}: {len(failures)} failed shard(s) or stage(s); the others completed "
            f"(`openmobile rerun --failed --run {run}` re-runs only these):\n" + "\n".join(lines)
        )


def _failures(summary: dict[str, Any]) -> list[dict[str, str]]:
    stage = str(summary.get("stage", ""))
    return [
        {"stage": stage, "shard": name, "app": split_shard_name(name)[0], "error": error}
        for name, error in sorted(summary["failed"].items())
    ]


def _succeeded(summary: dict[str, Any]) -> list[str]:
    """The apps a stage completed (done now or earlier), without any app that has a failed shard."""
    failed = {split_shard_name(n)[0] for n in summary["failed"]}
    apps = [split_shard_name(n)[0] for n in [*summary["done"], *summary["skipped"]]]
    return [a for a in dict.fromkeys(apps) if a not in failed]


@flow(name="pipeline", flow_run_name=flow_run_namer("pipeline"), log_prints=True)
def pipeline_flow(
    params: PipelineParams = PipelineParams(),
    config: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Run the switched-on stages of ``params`` in order for ``params.run``; returns ``{step:
    summary}``. ``config`` is the effective configuration (None: this host's, as the CLI reads it).
    Raises ``PipelineFailed`` (the flow run ends Failed) when any shard or later step failed, after
    every stage has run for the apps that succeeded."""
    log = get_run_logger()
    run, on, budgets = params.run, params.stages, params.budgets
    tag_flow_run(run, "pipeline")
    settings = flow_settings(config)
    if params.devices:
        settings = settings.with_overrides({"devices.spec": params.devices})
    config = settings.model_dump(mode="json")
    seed = params.seed
    summaries: dict[str, Any] = {}
    failures: list[dict[str, str]] = []
    apps: list[str] | None = params.apps  # None: every app the stage finds in the run

    def ran(step: str, call: Callable[[], dict[str, Any]]) -> list[str]:
        summaries[step] = summary = summary_of(call)
        failures.extend(_failures(summary))
        return _succeeded(summary)

    if on.explore:
        with stage_tags(run, "explore"):
            apps = ran(
                "explore",
                lambda: explore_flow(
                    run=run,
                    apps=apps,
                    sessions_per_app=budgets.sessions_per_app,
                    steps=budgets.steps,
                    seed=seed,
                    config=config,
                ),
            )
    if on.memory and _any(apps):
        with stage_tags(run, "memory"):
            apps = ran("memory", lambda: memory_flow(run=run, apps=apps, seed=seed, config=config))
            if "*" in (apps or []):  # one global memory shard (memory.per_app: false) covers every app
                apps = None
    if on.synthesize and _any(apps):
        with stage_tags(run, "synthesize"):
            apps = ran(
                "synthesize",
                lambda: synthesize_flow(
                    run=run, apps=apps, seed=seed, config=config, max_screens=budgets.max_screens_per_app
                ),
            )
    if on.rollout and _any(apps):
        accepted = accepted_tasks(settings, run)
        playable = [a for a in (apps if apps is not None else accepted) if a in accepted]
        if not playable:
            log.info(
                "run %s: no accepted tasks for %s; nothing to roll out", run, ", ".join(apps or ["any app"])
            )
        else:
            with stage_tags(run, "rollout"):
                ran(
                    "rollout",
                    lambda: rollout_flow(
                        run=run,
                        strategy=params.strategy,
                        apps=playable,
                        limit=budgets.rollout_limit,
                        seed=seed,
                        config=config,
                    ),
                )
    if on.export:
        _step(summaries, failures, run, "export", lambda: export_flow(
            run=run, format=params.export_format, config=config, overwrite=True
        ))  # fmt: skip
    if on.analyze:
        _step(summaries, failures, run, "analyze", lambda: analysis_flow(run=run, config=config, seed=seed))
        _step(summaries, failures, run, "report", lambda: report_flow(run=run, config=config, seed=seed))

    _publish(run, summaries, failures, str(default_out(settings)) if "export" in summaries else None)
    if failures:
        raise PipelineFailed(run, failures, summaries)
    return summaries


def _any(apps: list[str] | None) -> bool:
    """Whether a stage has apps to work on (None means every app of the run)."""
    return apps is None or bool(apps)


def _step(
    summaries: dict[str, Any],
    failures: list[dict[str, str]],
    run: str,
    step: str,
    call: Callable[[], dict[str, Any]],
) -> None:
    """Run a step that has no shards (export, analyze, report); its failure is a row, not the end."""
    try:
        with stage_tags(run, step):
            summaries[step] = call()
    except OpenMobileError as exc:
        failures.append({"stage": step, "shard": "-", "app": "-", "error": f"{type(exc).__name__}: {exc}"})


def _publish(
    run: str, summaries: dict[str, Any], failures: list[dict[str, str]], export_dir: str | None
) -> None:
    """The pipeline's markdown summary artifact (and, when something failed, the failure table)."""
    lines = [f"# Pipeline run `{run}`", "", "| step | done | done earlier | failed |", "|---|---|---|---|"]
    for step in STEPS:
        s = summaries.get(step)
        if isinstance(s, dict) and "done" in s:
            lines.append(
                f"| {s.get('stage', step)} | {len(s['done'])} | {len(s['skipped'])} | {len(s['failed'])} |"
            )
        elif s is not None:
            lines.append(f"| {step} | yes | | |")
        elif any(f["stage"] == step for f in failures):
            lines.append(f"| {step} | | | failed |")
    export = summaries.get("export")
    if export_dir and isinstance(export, dict):
        lines += ["", f"Export: {export.get('samples', 0)} samples from {export.get('trajectories', 0)} "
                  f"trajectories in [`{export_dir}`](file://{export_dir})"]  # fmt: skip
    report = summaries.get("report")
    if isinstance(report, dict) and report.get("index"):
        lines += ["", f"Report: [`{report['index']}`](file://{report['index']})"]
    if failures:
        lines += [
            "",
            f"**{len(failures)} failed** — `openmobile rerun --failed --run {run}` re-runs only these:",
            "",
        ]
        lines += ["| stage | shard | error |", "|---|---|---|"]
        lines += [f"| {f['stage']} | {f['shard']} | {f['error'][:200].replace('|', '/')} |" for f in failures]
        create_table_artifact(
            table=failures,
            key=artifact_key("pipeline", run, "failed"),
            description=f"what failed in run {run}",
        )
    create_markdown_artifact(
        markdown="\n".join(lines), key=artifact_key("pipeline", run), description=f"pipeline run {run}"
    )
