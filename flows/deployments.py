"""The factory's Prefect deployments, schedules, work pools and global concurrency limits, as
``deploy/prefect.yaml`` declares them: read into typed specs, built as MODULE-entrypoint
``RunnerDeployment``s, registered on the server at ``PREFECT_API_URL`` or served from one process.
Also the UI's "Retry" of a flow run, made as the UI makes it (docs/deployments.md).
"""

from __future__ import annotations

import importlib
import inspect
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any
from uuid import UUID

import yaml
from prefect import Flow
from prefect.client.orchestration import get_client
from prefect.client.schemas.actions import DeploymentScheduleCreate, WorkPoolCreate
from prefect.client.schemas.schedules import CronSchedule, IntervalSchedule
from prefect.deployments.runner import EntrypointType, RunnerDeployment
from prefect.exceptions import ObjectNotFound
from prefect.settings import PREFECT_API_URL
from prefect.workers.process import ProcessWorker

from openmobile_core.config import Settings
from openmobile_core.device.pool import concurrency_name, parse_spec
from openmobile_core.errors import ConfigError
from openmobile_core.llm.slots import endpoint_limits
from tasks.runtime import host_name

DEFAULT_FILE = Path(__file__).resolve().parents[1] / "deploy" / "prefect.yaml"
# The work pool the file names for the flows that own the store; orchestration.work_pool renames it.
DEFAULT_POOL = "openmobile"
_ENTRYPOINT = re.compile(r"^(?P<path>[A-Za-z0-9_/]+)\.py:(?P<attr>[A-Za-z_][A-Za-z0-9_]*)$")
_SCHEDULE_KEYS = {"cron", "interval", "timezone", "active", "slug", "parameters", "anchor_date"}
_ENTRY_KEYS = {
    "name", "entrypoint", "description", "tags", "work_pool", "parameters", "schedules",
    "concurrency_limit", "version", "pull", "build", "push", "enforce_parameter_schema",
}  # fmt: skip


@dataclass(frozen=True, slots=True)
class ScheduleSpec:
    """One schedule of a deployment: a cron or an interval (seconds), inactive unless ``active``."""

    slug: str
    cron: str | None = None
    interval: float | None = None
    timezone: str | None = None
    active: bool = False
    parameters: Mapping[str, Any] = field(default_factory=dict)
    anchor_date: str | None = None  # interval schedules: ISO time the intervals count from

    def create(self, active: bool | None) -> DeploymentScheduleCreate:
        """The schedule to send; ``active`` None leaves the server's switch as it is (an update must
        not pause a schedule an operator turned on in the UI)."""
        if self.cron is not None:
            schedule: CronSchedule | IntervalSchedule = CronSchedule(cron=self.cron, timezone=self.timezone)
        else:
            anchor = {"anchor_date": datetime.fromisoformat(self.anchor_date)} if self.anchor_date else {}
            schedule = IntervalSchedule(
                interval=timedelta(seconds=float(self.interval or 0)), timezone=self.timezone, **anchor
            )
        fields: dict[str, Any] = {
            "schedule": schedule,
            "slug": self.slug,
            "parameters": dict(self.parameters),
        }
        if active is not None:
            fields["active"] = active
        return DeploymentScheduleCreate(**fields)


@dataclass(frozen=True, slots=True)
class DeploymentSpec:
    """One entry of the file: which flow (``flows/x.py:attr``), its stable name, pool, tags,
    default parameters and schedules."""

    name: str
    entrypoint: str  # the file form Prefect's CLI uses: flows/pipeline.py:pipeline_flow
    work_pool: str
    tags: tuple[str, ...] = ()
    description: str = ""
    parameters: Mapping[str, Any] = field(default_factory=dict)
    schedules: tuple[ScheduleSpec, ...] = ()
    concurrency_limit: int | None = None

    @property
    def module_entrypoint(self) -> str:
        """``flows/pipeline.py:pipeline_flow`` → ``flows.pipeline.pipeline_flow`` (Prefect's module form)."""
        m = _ENTRYPOINT.match(self.entrypoint)
        assert m is not None  # checked when the spec was read
        return f"{m['path'].replace('/', '.')}.{m['attr']}"

    def flow(self) -> Flow:
        """The flow object, imported by module path (never by file: a worker has the package)."""
        module, _, attr = self.module_entrypoint.rpartition(".")
        found = getattr(importlib.import_module(module), attr, None)
        if not isinstance(found, Flow):
            raise ConfigError(f"deployment {self.name}: {self.entrypoint} is not a Prefect flow")
        return found

    @property
    def full_name(self) -> str:
        """``<flow name>/<deployment name>``, e.g. ``pipeline/openmobile-pipeline``."""
        return f"{self.flow().name}/{self.name}"


def load_specs(path: Path | str = DEFAULT_FILE) -> list[DeploymentSpec]:
    """Every deployment of a prefect.yaml, checked (unknown keys, entrypoints, duplicate names,
    schedules) before anything is registered: a ``ConfigError`` names the entry and the problem."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read deployments file {path}: {exc}") from exc
    entries = (data or {}).get("deployments") if isinstance(data, dict) else None
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"{path}: no `deployments:` list")
    specs = [_spec(path, i, entry) for i, entry in enumerate(entries)]
    names = [s.name for s in specs]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ConfigError(f"{path}: deployment name(s) {', '.join(dupes)} appear twice")
    return specs


def _spec(path: Path, index: int, entry: Any) -> DeploymentSpec:
    where = f"{path}: deployments[{index}]"
    if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
        raise ConfigError(f"{where}: each deployment needs a `name`")
    where = f"{path}: deployment {entry['name']}"
    unknown = sorted(set(entry) - _ENTRY_KEYS)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)}")
    entrypoint = entry.get("entrypoint")
    if not isinstance(entrypoint, str) or not _ENTRYPOINT.match(entrypoint):
        raise ConfigError(
            f"{where}: entrypoint must look like flows/pipeline.py:pipeline_flow, got {entrypoint!r}"
        )
    pool = entry.get("work_pool") or {}
    if not isinstance(pool, dict) or not isinstance(pool.get("name", DEFAULT_POOL), str):
        raise ConfigError(f"{where}: work_pool must be a mapping with a `name`")
    parameters = entry.get("parameters") or {}
    if not isinstance(parameters, dict):
        raise ConfigError(f"{where}: parameters must be a mapping")
    schedules = entry.get("schedules") or []
    if not isinstance(schedules, list):
        raise ConfigError(f"{where}: schedules must be a list")
    return DeploymentSpec(
        name=entry["name"],
        entrypoint=entrypoint,
        work_pool=pool.get("name", DEFAULT_POOL),
        tags=tuple(str(t) for t in entry.get("tags") or ()),
        description=str(entry.get("description") or ""),
        parameters=parameters,
        schedules=tuple(_schedule(where, i, s) for i, s in enumerate(schedules)),
        concurrency_limit=entry.get("concurrency_limit"),
    )


def _schedule(where: str, index: int, raw: Any) -> ScheduleSpec:
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: schedules[{index}] must be a mapping")
    unknown = sorted(set(raw) - _SCHEDULE_KEYS)
    if unknown:
        raise ConfigError(f"{where}: schedules[{index}]: unknown key(s) {', '.join(unknown)}")
    if ("cron" in raw) == ("interval" in raw):
        raise ConfigError(f"{where}: schedules[{index}] needs exactly one of cron, interval")
    if "interval" in raw and (not isinstance(raw["interval"], int | float) or raw["interval"] <= 0):
        raise ConfigError(f"{where}: schedules[{index}]: interval is a positive number of seconds")
    # A stable slug makes a re-deploy update the schedule in place instead of adding another.
    slug = str(raw.get("slug") or f"schedule-{index}")
    return ScheduleSpec(
        slug=slug,
        cron=raw.get("cron"),
        interval=raw.get("interval"),
        timezone=raw.get("timezone"),
        active=bool(raw.get("active", False)),
        parameters=raw.get("parameters") or {},
        anchor_date=str(raw["anchor_date"]) if raw.get("anchor_date") else None,
    )


def select(specs: list[DeploymentSpec], only: Iterable[str] | None) -> list[DeploymentSpec]:
    """The specs named in ``only`` (deployment names or ``flow/deployment``); all when None."""
    wanted = [w for w in only or () if w]
    if not wanted:
        return specs
    by_name = {s.name: s for s in specs} | {s.full_name: s for s in specs}
    missing = [w for w in wanted if w not in by_name]
    if missing:
        raise ConfigError(
            f"no deployment named {', '.join(missing)}; the file has {', '.join(s.name for s in specs)}"
        )
    return list({by_name[w].name: by_name[w] for w in wanted}.values())


def build(
    spec: DeploymentSpec,
    *,
    pools: Mapping[str, str] | None = None,
    activate: bool = False,
    exists: bool = False,
) -> RunnerDeployment:
    """The ``RunnerDeployment`` of ``spec`` with a MODULE entrypoint; ``pools`` renames work pools
    (the file's ``openmobile`` → ``orchestration.work_pool``). Schedules are active when the file or
    ``activate`` says so; otherwise a new deployment's are created paused and an existing one's keep
    the switch they have on the server (``exists``)."""
    pool = (pools or {}).get(spec.work_pool, spec.work_pool)
    flow = spec.flow()
    accepted = set(inspect.signature(flow.fn).parameters)
    for where, params in [("parameters", spec.parameters)] + [
        (f"schedule {s.slug} parameters", s.parameters) for s in spec.schedules
    ]:
        unknown = sorted(set(params) - accepted)
        if unknown:
            raise ConfigError(
                f"deployment {spec.name}: {where} {', '.join(unknown)} are not parameters of flow "
                f"{flow.name} ({', '.join(sorted(accepted))})"
            )

    def active(s: ScheduleSpec) -> bool | None:
        if s.active or activate:
            return True
        return None if exists else False

    return flow.to_deployment(
        name=spec.name,
        work_pool_name=pool,
        entrypoint_type=EntrypointType.MODULE_PATH,
        tags=list(spec.tags),
        description=spec.description or None,
        parameters=dict(spec.parameters),
        schedules=[s.create(active(s)) for s in spec.schedules],
        concurrency_limit=spec.concurrency_limit,
    )


def require_api_url() -> str:
    """The server deployments go to: an ephemeral server would forget them when this process ends."""
    url = PREFECT_API_URL.value()
    if not url:
        raise ConfigError(
            "PREFECT_API_URL is not set: deployments, schedules and limits must go to a running Prefect "
            "server (e.g. `prefect server start`, then export PREFECT_API_URL=http://127.0.0.1:4200/api)"
        )
    return url


def ensure_work_pool(name: str, type: str = "process") -> bool:
    """Create the work pool ``name`` when it is missing (a process pool with Prefect's default job
    template); True when it was created. An existing pool is left as it is."""
    with get_client(sync_client=True) as client:
        try:
            client.read_work_pool(name)
            return False
        except ObjectNotFound:
            pass
        if type != "process":
            raise ConfigError(
                f"work pool {name!r} is missing; create it with `prefect work-pool create {name} --type {type}`"
            )
        client.create_work_pool(
            WorkPoolCreate(
                name=name, type=type, base_job_template=ProcessWorker.get_default_base_job_template()
            )
        )
        return True


@dataclass(frozen=True, slots=True)
class Registered:
    full_name: str
    id: UUID
    work_pool: str
    schedules: int


def register(
    specs: list[DeploymentSpec], *, pools: Mapping[str, str] | None = None, activate: bool = False
) -> list[Registered]:
    """Apply every spec to the server at ``PREFECT_API_URL`` (creating missing work pools): a
    deployment that exists is updated in place (same id, schedules matched by slug), never duplicated."""
    require_api_url()
    built = _built(specs, pools=pools, activate=activate)
    for pool in sorted({d.work_pool_name for _, d in built if d.work_pool_name}):
        ensure_work_pool(pool)
    out = []
    for spec, deployment in built:
        deployment_id = deployment.apply()
        out.append(
            Registered(
                f"{deployment.flow_name}/{spec.name}",
                deployment_id,
                deployment.work_pool_name or "",
                len(spec.schedules),
            )
        )
    return out


def _built(
    specs: list[DeploymentSpec], *, pools: Mapping[str, str] | None, activate: bool
) -> list[tuple[DeploymentSpec, RunnerDeployment]]:
    """Every spec built (all checked before anything is applied), knowing which already exist."""
    with get_client(sync_client=True) as client:
        existing = {s.name for s in specs if _exists(client, s.full_name)}
    return [(s, build(s, pools=pools, activate=activate, exists=s.name in existing)) for s in specs]


def _exists(client: Any, full_name: str) -> bool:
    try:
        client.read_deployment_by_name(full_name)
    except ObjectNotFound:
        return False
    return True


def serve_all(specs: list[DeploymentSpec], *, activate: bool = False, limit: int | None = 1) -> None:
    """Serve every spec with its schedules from this process (one machine, no work pool): blocks
    until interrupted. ``limit`` bounds concurrent flow runs (1: they share one DuckDB file)."""
    from prefect import serve

    require_api_url()
    deployments = [d for _, d in _built(specs, pools=None, activate=activate)]
    for deployment in deployments:
        deployment.work_pool_name = None  # served, not pooled (Prefect warns otherwise)
    # Leave the schedules' switches to the operator: Prefect would pause them all on shutdown.
    serve(*deployments, limit=limit, pause_on_shutdown=False)


# concurrency limits ------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class LimitSpec:
    name: str
    limit: int
    what: str


def limits_for(
    settings: Settings, host: str | None = None, device_slots: int | None = None
) -> list[LimitSpec]:
    """The global concurrency limits this host's runs hold (docs/deployments.md): its device pool
    ``devices-<host>-<spec>`` (slots: the pool's size; ``adb:auto`` counts what adb lists now, or
    ``device_slots``) and one ``model-<slug>`` per configured model endpoint (its ``max_concurrency``)."""
    host = host or host_name(settings.orchestration)
    spec = settings.devices.spec
    size = device_slots or _pool_size(settings)
    limits = [LimitSpec(concurrency_name(spec, host), size, f"device pool {spec} on {host}")]
    limits += [
        LimitSpec(name, n, "model endpoint") for name, n in sorted(endpoint_limits(settings.models).items())
    ]
    return limits


def _pool_size(settings: Settings) -> int:
    parsed = parse_spec(settings.devices.spec)
    if parsed.kind == "sim":
        return parsed.count
    if not parsed.auto:
        return len(parsed.serials)
    from openmobile_core.device.pool import DevicePool  # adb:auto: ask adb what it lists now

    pool = DevicePool(settings.devices.spec, settings.devices, seed=settings.seed)
    try:
        return pool.size
    finally:
        pool.close()


def ensure_limits(limits: list[LimitSpec]) -> None:
    """Create or update each limit to its size (idempotent: an existing limit is resized, not doubled)."""
    require_api_url()
    with get_client(sync_client=True) as client:
        for spec in limits:
            client.upsert_global_concurrency_limit_by_name(spec.name, spec.limit)


# the UI's retry ------------------------------------------------------------------------------------
RETRY_STATE = {"type": "SCHEDULED", "name": "AwaitingRetry", "message": "Retry from the UI"}


def retry_flow_run(flow_run_id: UUID | str) -> None:
    """What the Prefect UI's "Retry" button does (prefect-ui-library ``WorkspaceFlowRunsApi.retryFlowRun``):
    ``POST /flow_runs/<id>/set_state`` with a forced scheduled ``AwaitingRetry`` state; the run's
    worker picks it up again and the pipeline re-runs only what is not done."""
    require_api_url()
    with get_client(sync_client=True) as client:
        response = client.request(
            "POST",
            "/flow_runs/{id}/set_state",
            path_params={"id": str(flow_run_id)},
            json={"state": RETRY_STATE, "force": True},
        )
        response.raise_for_status()
