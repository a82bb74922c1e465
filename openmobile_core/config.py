"""The one configuration model (paper defaults), loaded once at the entry from YAML, env and flags.

Precedence, lowest first: defaults → ``openmobile.yaml`` → environment variables → CLI flags. The
environment is ``OPENMOBILE_…`` (nested with ``__``, e.g. ``OPENMOBILE_EXPLORE__STEPS=12``) plus adb's
own ``ANDROID_ADB_SERVER_PORT`` for ``devices.adb_port`` (``OPENMOBILE_DEVICES__ADB_PORT`` wins when
both are set). Only entry points (the CLI, flow entry functions) call ``load_config``, handing it the
environment; the core receives the frozen result and never reads ``os.environ``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator
from pydantic_settings import BaseSettings, PydanticBaseSettingsSource, SettingsConfigDict

from openmobile_core.errors import ConfigError

ROLES: tuple[str, ...] = (
    "annotator",
    "generator",
    "goal",
    "judge",
    "expert",
    "learner",
    "monitor",
    "rewriter",
    "text_input",
    "decomposer",
)
OFFLINE = "offline"

# Names that become file names, shard ids, Prefect tags and adb shell arguments: one rule each, checked
# by the CLI and by every flow entry alike (a flow run can be started from the UI with any parameters).
_RUN_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
_PACKAGE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)+$")
MAX_PACKAGE_NAME = 255  # Android's own limit on a package name


def check_run_name(name: object) -> str:
    """``name`` if it is a valid run name (letters, digits, ``_ - .``, max 64, not starting with a
    punctuation mark: never a path, a shell word or an empty string); ``ConfigError`` otherwise."""
    if not isinstance(name, str) or not _RUN_NAME.match(name):
        raise ConfigError(f"bad run name {_shown(name)}: use letters, digits, '_', '-', '.' (max 64)")
    return name


def check_package(name: object) -> str:
    """``name`` if it is an Android package name (``com.example.app``: dot-separated identifiers, max
    255); ``ConfigError`` otherwise (a path such as ``../x``, a shell word such as ``a;rm``, empty)."""
    if not isinstance(name, str) or len(name) > MAX_PACKAGE_NAME or not _PACKAGE_NAME.match(name):
        raise ConfigError(
            f"bad package name {_shown(name)}: expected an Android package such as com.example.app "
            f"(letters, digits and '_' in dot-separated parts, max {MAX_PACKAGE_NAME})"
        )
    return name


def _shown(value: object) -> str:
    """A bad name as an error shows it: quoted, cut after 80 characters."""
    text = repr(value)
    return text if len(text) <= 82 else f"{text[:80]}…' ({len(str(value))} characters)"


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ModelConfig(_Section):
    """One role's model: a litellm model string (or ``offline``) and how to call it."""

    model: str = OFFLINE
    api_base: str | None = None
    api_key_env: str | None = Field(default=None, description="name of the env var holding the key")
    temperature: float = Field(default=0.0, ge=0, le=2)
    max_tokens: int = Field(default=4096, gt=0)
    timeout: float = Field(default=120.0, gt=0)
    max_concurrency: int = Field(default=8, gt=0, le=1024)
    max_retries: int = Field(default=5, ge=0, le=20)
    max_image_side: int = Field(default=1280, ge=64)
    reasks: int = Field(default=2, ge=0, le=5)

    @property
    def is_offline(self) -> bool:
        return self.model == OFFLINE


class RetryConfig(_Section):
    """Backoff between retries of a model call (the number of retries is each role's ``max_retries``):
    ``base_delay · 2^(n-1)`` seconds capped at ``max_delay``, jittered; a Retry-After header wins,
    up to ``max_retry_after``."""

    base_delay: float = Field(default=1.0, ge=0)
    max_delay: float = Field(default=60.0, ge=0)
    jitter: float = Field(default=0.5, ge=0, le=1)
    max_retry_after: float = Field(default=120.0, ge=0)


class ModelsConfig(_Section):
    retry: RetryConfig = RetryConfig()
    annotator: ModelConfig = ModelConfig()
    generator: ModelConfig = ModelConfig()
    goal: ModelConfig = ModelConfig()
    judge: ModelConfig = ModelConfig()
    expert: ModelConfig = ModelConfig()
    learner: ModelConfig = ModelConfig()
    monitor: ModelConfig = ModelConfig()
    rewriter: ModelConfig = ModelConfig()
    text_input: ModelConfig = ModelConfig()
    decomposer: ModelConfig = ModelConfig()

    def role(self, name: str) -> ModelConfig:
        if name not in ROLES:
            raise ConfigError(f"unknown model role {name!r}; roles are {', '.join(ROLES)}")
        return getattr(self, name)


class SimConfig(_Section):
    """Simulated-phone options (latency model and fault injection are off by default)."""

    latency: bool = False
    latency_scale: float = Field(default=1.0, ge=0)
    disconnect_rate: float = Field(default=0.0, ge=0, le=1)
    crash_rate: float = Field(default=0.0, ge=0, le=1)
    anr_rate: float = Field(default=0.0, ge=0, le=1)
    bad_hierarchy_rate: float = Field(default=0.0, ge=0, le=1)
    blank_screenshot_rate: float = Field(default=0.0, ge=0, le=1)
    broken_apps: tuple[str, ...] = Field(
        default=(),
        description="packages that never start (launch fails with a permanent device error): fault "
        "injection for the tests of failed shards",
    )
    dead_devices: tuple[str, ...] = Field(
        default=(),
        description="serials of the pool that never come back (every call disconnects): fault injection "
        "for the tests of quarantine",
    )
    hierarchy_padding: int = Field(
        default=0,
        ge=0,
        description="bytes of padding added to every hierarchy dump inside the app (fault injection: "
        "an app whose accessibility tree is huge)",
    )


class DevicesConfig(_Section):
    spec: str = Field(default="sim:2", description="sim:N | adb:SERIAL,… | adb:auto")
    reset: Literal["snapshot", "app_data", "pm_clear", "emulator_snapshot"] = "snapshot"
    health_timeout: float = Field(default=10.0, gt=0)
    quarantine_after: int = Field(default=3, ge=1)
    stable_timeout: float = Field(default=5.0, gt=0)
    call_timeout: float = Field(default=20.0, gt=0)
    adb_host: str = Field(default="127.0.0.1", description="adb server of adb: pools")
    adb_port: int = Field(
        default=5037,
        ge=1,
        le=65535,
        description="adb server port (env: ANDROID_ADB_SERVER_PORT, or OPENMOBILE_DEVICES__ADB_PORT)",
    )
    app_labels: dict[str, str] = Field(
        default_factory=dict,
        description="adb: pools: package → app label (explore.apps 'all' means these packages); "
        "a package without one is labelled by its name",
    )
    emulator_snapshot: str = Field(default="openmobile", description="snapshot for reset=emulator_snapshot")
    max_hierarchy_bytes: int = Field(
        default=10_000_000,
        ge=10_000,
        description="a hierarchy dump larger than this (UTF-8 bytes) is refused with a permanent error "
        "(HierarchyTooLargeError) before it is parsed: real screens dump well under 1 MB",
    )
    sim: SimConfig = SimConfig()

    @field_validator("spec")
    @classmethod
    def _spec_shape(cls, value: str) -> str:
        kind, _, rest = value.partition(":")
        if kind not in ("sim", "adb") or not rest:
            raise ValueError("expected 'sim:N', 'adb:SERIAL,…' or 'adb:auto'")
        if kind == "sim" and (not rest.isdigit() or int(rest) < 1):
            raise ValueError("sim:N needs a positive device count")
        return value


class ExploreConfig(_Section):
    sessions_per_app: int = Field(default=10, ge=1)
    steps: int = Field(default=10, ge=1, le=1000)
    policy: Literal["random", "frontier"] = "random"
    element_weight: float = Field(default=10.0, ge=0)
    scroll_weight: float = Field(default=3.0, ge=0)
    back_weight: float = Field(default=3.0, ge=0)
    long_press_ratio: float = Field(default=0.1, ge=0, le=1)
    apps: str = "all"
    session_attempts: int = Field(
        default=3,
        ge=1,
        description="plays of a session on transient device faults (it restarts from its seed)",
    )


# The simulated phone's status bar: its top 96 of 2400 rows (sim/theme.py; a test keeps them equal).
SIM_STATUS_BAR_FRACTION = 96 / 2400


class MemoryConfig(_Section):
    phash_size: int = Field(default=16, ge=4, le=64)
    similarity_threshold: float = Field(default=0.95, gt=0, le=1)
    per_app: bool = True
    mask_status_bar: bool = False
    status_bar_fraction: float = Field(
        default=SIM_STATUS_BAR_FRACTION,
        gt=0,
        lt=1,
        description="share of the screen height that mask_status_bar paints out (default: the simulated phone's)",
    )
    embedding_model: str = Field(
        default="all-MiniLM-L6-v2",
        description="sentence-transformers name or path, or 'litellm:<model>' for a litellm embedding model",
    )
    embedding_api_base: str | None = None
    embedding_api_key_env: str | None = Field(default=None, description="env var holding the embedding key")
    embedding_batch_size: int = Field(default=64, ge=1)
    diversity_threshold: float = Field(default=0.8, gt=0, le=1)
    long_term_k: int = Field(default=30, ge=0)
    predecessors: int = Field(default=1, ge=0)
    successors: int = Field(default=3, ge=0)


class SynthesisConfig(_Section):
    """Task synthesis and its quality filter (paper §3.1 and appendix; docs/synthesis.md)."""

    strategy: Literal["memory", "coupled", "reverse"] = Field(
        default="memory",
        description="memory (the paper's), coupled (one exploration session as context), reverse (OS-Genesis-style)",
    )
    min_predecessors: int = Field(default=1, ge=0, description="a candidate screen has at least this many")
    max_screens_per_app: int = Field(default=40, ge=1, description="candidate sources per app")
    max_screens_per_run: int | None = Field(default=None, ge=1, description="candidate sources per run")
    min_tasks_per_screen: int = Field(default=1, ge=1)
    max_tasks_per_screen: int = Field(default=3, ge=1)
    min_clarity: int = Field(default=4, ge=1, le=5)
    min_reasonableness: int = Field(default=4, ge=1, le=5)
    dedup_threshold: float = Field(default=0.8, gt=0, le=1)
    cap_per_app: int = Field(default=100, ge=1)
    dedup_against_runs: tuple[str, ...] = Field(
        default=(), description="earlier runs whose accepted tasks new tasks must not repeat"
    )
    dedup_against_file: str | None = Field(
        default=None,
        description="a task file (JSONL with 'instruction', or one instruction a line) new tasks must not repeat",
    )
    dedup_against_threshold: float = Field(default=0.9, gt=0, le=1)


class RolloutConfig(_Section):
    """Policy-switching rollout (paper §3.2, appendix "Policy-Switching Rollout Settings"; docs/rollout.md)."""

    strategy: Literal["expert", "self_evolution", "random_switch", "error_intervention"] = (
        "error_intervention"
    )
    max_steps: int = Field(default=30, ge=1, description="steps per episode")
    repeat_limit: int = Field(
        default=10, ge=2, description="the same action this many times in a row ends it"
    )
    switch_probability: float = Field(
        default=0.5,
        ge=0,
        le=1,
        description="random_switch: P(the learner's action is used) on a disagreement",
    )
    min_expert_steps: int = Field(
        default=3, ge=1, description="error_intervention: expert steps per takeover"
    )
    max_interventions: int = Field(default=2, ge=0, description="after the last one the expert keeps control")
    round: int = Field(
        default=0, ge=0, description="self_evolution: the round (each has its learner endpoint)"
    )
    expert_error_rate: float = Field(
        default=0.05, ge=0, le=1, description="offline:planner: share of steps where the expert errs (ε_e)"
    )
    learner_error_rate: float = Field(
        default=0.3, ge=0, le=1, description="offline:noisy: share of steps where the learner errs (ε)"
    )
    learner_error_decay: float = Field(
        default=0.7, gt=0, le=1, description="offline:noisy: ε is multiplied by this per self-evolution round"
    )
    success_source: Literal["auto", "checks", "judge", "claimed"] = Field(
        default="auto", description="auto: the goal checks when the task has them, else the judge"
    )
    rewrite_reasoning: bool = Field(
        default=True, description="rewrite the thought of steps that become samples"
    )
    episode_attempts: int = Field(
        default=3, ge=1, description="plays of an episode on transient device errors"
    )
    tasks_per_shard: int = Field(
        default=25, ge=1, description="an app's tasks are split in slices of this size"
    )
    planner_budget: int = Field(
        default=4000, ge=10, description="offline:planner: phone states one search may expand"
    )


class ExportConfig(_Section):
    """SFT export (paper §4.1; docs/export.md): which trajectories and steps become samples, and how."""

    format: Literal["llamafactory", "jsonl", "parquet", "official"] = "llamafactory"
    dataset_name: str = Field(
        default="openmobile", pattern=r"^[A-Za-z0-9_.-]+$", description="names the dataset_info.json entries"
    )
    rewrite_reasoning: bool = Field(
        default=True, description="samples use the rewritten thought and conclusion when a step has them"
    )
    model_format: Literal["qwen3vl", "qwen25vl"] = Field(
        default="qwen3vl", description="qwen3vl: 0-999 grid; qwen25vl: pixels of the smart_resize'd image"
    )
    sample_policies: tuple[Literal["expert", "learner"], ...] = Field(
        default=("expert",), min_length=1, description="switching strategies: whose steps become samples"
    )
    min_success: Literal["configured", "verified", "judge", "claimed", "any"] = Field(
        default="configured", description="configured: the rollout's success field; any: keep failures too"
    )
    history_images: int = Field(
        default=0, ge=0, le=8, description="also give the last K screenshots as images"
    )
    validation_fraction: float = Field(default=0.1, ge=0, lt=1, description="share held out, by trajectory")
    split_by: Literal["trajectory", "app"] = Field(
        default="trajectory", description="app: whole apps go to one split"
    )
    split_seed: int = 0
    json_lines: bool = Field(default=False, description="llamafactory: one JSONL per split instead of JSON")
    embed_images: bool = Field(default=False, description="parquet: also embed the PNG bytes")


class AnalysisConfig(_Section):
    """Overlap with a benchmark, removal subsets and functionality coverage (paper §5.3; docs/analysis.md)."""

    benchmark: str | None = Field(
        default=None,
        description="benchmark instructions (TSV with an 'instruction' column, or JSONL); "
        "default: the packaged AndroidWorld test set",
    )
    overlap_threshold: float = Field(
        default=0.7, gt=-1, le=1, description="cosine above which an instruction counts as overlapping"
    )
    histogram_bins: int = Field(default=20, ge=2, le=200)
    coverage_threshold: float = Field(
        default=0.7,
        gt=-1,
        le=1,
        description="a benchmark functionality is covered by a synthetic one at this cosine or more",
    )
    coverage_points: int = Field(default=10, ge=2, le=200, description="sizes on the coverage curve")
    coverage_repeats: int = Field(
        default=5, ge=1, le=100, description="seeded subsample orders averaged per curve"
    )
    removal_percents: tuple[int, ...] = Field(
        default=(10, 20, 40), description="shares (%) of the most benchmark-similar instructions removed"
    )
    report_page_size: int = Field(default=50, ge=1, description="trajectories per report index page")

    @field_validator("removal_percents")
    @classmethod
    def _percents(cls, value: tuple[int, ...]) -> tuple[int, ...]:
        if any(not 0 < v < 100 for v in value):
            raise ValueError("removal percents must be between 0 and 100 (exclusive)")
        return tuple(sorted(set(value)))


class OrchestrationConfig(_Section):
    """How flows retry shards: attempts after the first, and the first backoff (doubles each time)."""

    retries: int = Field(default=2, ge=0, le=10)
    retry_delay: float = Field(default=2.0, ge=0)
    lease_timeout: float = Field(default=600.0, gt=0)
    global_concurrency: bool = Field(
        default=False,
        description="also hold a slot of the Prefect global concurrency limits named after the device pool "
        "and each model endpoint (`openmobile deploy` creates them; docs/operations.md) for runs that span "
        "processes",
    )
    work_pool: str = Field(default="openmobile", description="Prefect work pool of the deployments")
    host: str | None = Field(
        default=None,
        description="this host's name in concurrency limits and shard records (default: the hostname)",
    )
    shard_deployment: str | None = Field(
        default=None,
        description="`flow/deployment` that runs one device shard (explore, rollout) on a work-pool worker "
        "(e.g. `shard/openmobile-shard`); its outputs come back through storage.shared_url. None: shards "
        "run as task runs in the flow's own process",
    )


class StorageConfig(_Section):
    """Where shards that run on other hosts leave their outputs for the flow that owns the store."""

    shared_url: str | None = Field(
        default=None,
        description="fsspec URL (a local path, file://, s3://…, gs://… where installed) for shard outputs "
        "(rows as Parquet, blobs by content hash); default <data_dir>/shared",
    )


class Settings(BaseSettings):
    """Effective configuration of one invocation."""

    model_config = SettingsConfigDict(
        env_prefix="OPENMOBILE_",
        env_nested_delimiter="__",
        extra="forbid",
        frozen=True,
    )

    data_dir: Path = Path("openmobile-data")
    seed: int = 0
    devices: DevicesConfig = DevicesConfig()
    models: ModelsConfig = ModelsConfig()
    explore: ExploreConfig = ExploreConfig()
    memory: MemoryConfig = MemoryConfig()
    synthesis: SynthesisConfig = SynthesisConfig()
    rollout: RolloutConfig = RolloutConfig()
    export: ExportConfig = ExportConfig()
    analysis: AnalysisConfig = AnalysisConfig()
    orchestration: OrchestrationConfig = OrchestrationConfig()
    storage: StorageConfig = StorageConfig()

    @classmethod
    def settings_customise_sources(
        cls,
        settings_cls: type[BaseSettings],
        init_settings: PydanticBaseSettingsSource,
        env_settings: PydanticBaseSettingsSource,
        dotenv_settings: PydanticBaseSettingsSource,
        file_secret_settings: PydanticBaseSettingsSource,
    ) -> tuple[PydanticBaseSettingsSource, ...]:
        # load_config layers file, env and flags itself (so each error names its origin); pydantic
        # reads nothing on its own.
        return (init_settings,)

    @property
    def db_path(self) -> Path:
        return self.data_dir / "openmobile.duckdb"

    @property
    def shared_url(self) -> str:
        """``storage.shared_url``, or the local folder ``<data_dir>/shared`` when none is set."""
        return self.storage.shared_url or str((self.data_dir / "shared").resolve())

    def with_overrides(self, flat: dict[str, Any]) -> Settings:
        """A validated copy with dotted keys replaced (``{"explore.steps": 5}``); ``None`` values are ignored."""
        updates = {k: v for k, v in flat.items() if v is not None}
        if not updates:
            return self
        merged = _deep_merge(self.model_dump(mode="json"), _nest(updates))
        try:
            return Settings.model_validate(merged)
        except ValidationError as exc:
            raise ConfigError(_describe(exc, "parameters")) from None


def _deep_merge(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config file: {exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    return data


ADB_PORT_ENV = "ANDROID_ADB_SERVER_PORT"


def _env_overrides(env: Mapping[str, str]) -> dict[str, Any]:
    """``OPENMOBILE_A__B=v`` → ``{"a": {"b": v}}`` so that env can beat the file key by key; adb's own
    ``ANDROID_ADB_SERVER_PORT`` is ``devices.adb_port`` unless ``OPENMOBILE_DEVICES__ADB_PORT`` is set."""
    out: dict[str, Any] = {}
    if env.get(ADB_PORT_ENV, "").strip():
        out["devices"] = {"adb_port": env[ADB_PORT_ENV].strip()}
    for name, value in env.items():
        if not name.startswith("OPENMOBILE_") or name == "OPENMOBILE_CONFIG":
            continue
        parts = name[len("OPENMOBILE_") :].lower().split("__")
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                break
        else:
            node[parts[-1]] = value
    return out


def _describe(exc: ValidationError, origin: str) -> str:
    lines = []
    for err in exc.errors():
        key = ".".join(str(p) for p in err["loc"]) or "(top level)"
        problem = err["msg"]
        if err["type"] == "extra_forbidden":
            problem = "unknown key"
        lines.append(f"{origin}: {key}: {problem}")
    return "\n".join(lines)


def load_config(
    path: Path | None = None,
    overrides: dict[str, Any] | None = None,
    *,
    env: Mapping[str, str],
) -> Settings:
    """Load the effective settings from the file, the given environment (the entry passes
    ``os.environ``) and flags. Raises ``ConfigError`` naming file, key and problem.

    ``seed`` is in the result's ``model_fields_set`` only when a file, the environment or a flag set
    it: an existing run keeps its recorded seed unless one is asked for explicitly."""
    if path is None and env.get("OPENMOBILE_CONFIG"):
        path = Path(env["OPENMOBILE_CONFIG"])
    if path is None and Path("openmobile.yaml").is_file():
        path = Path("openmobile.yaml")
    file_data = _read_yaml(path) if path is not None else {}
    env_data = _env_overrides(env)
    flags = {k: v for k, v in (overrides or {}).items() if v is not None}
    origin = str(path) if path is not None else "configuration"
    # Validate layer by layer so an error names where the bad value came from.
    try:
        Settings.model_validate(file_data)
    except ValidationError as exc:
        raise ConfigError(_describe(exc, origin)) from None
    merged = _deep_merge(_deep_merge(file_data, env_data), _nest(flags))
    try:
        return Settings.model_validate(merged)
    except ValidationError as exc:
        raise ConfigError(_describe(exc, "environment/flags (OPENMOBILE_… or --option)")) from None


def _nest(flat: dict[str, Any]) -> dict[str, Any]:
    """``{"explore.steps": 5}`` → ``{"explore": {"steps": 5}}``."""
    out: dict[str, Any] = {}
    for key, value in flat.items():
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return out


_SECRET_NAMES = ("key", "api_key", "token", "secret", "password")
_SECRET_SUFFIXES = ("_key", "_token", "_secret", "_password")


def redacted(settings: Settings) -> dict[str, Any]:
    """The settings as plain data with anything secret-looking masked (env var *names* stay)."""

    def scrub(value: Any, key: str = "") -> Any:
        if isinstance(value, dict):
            return {k: scrub(v, k) for k, v in value.items()}
        if isinstance(value, list):
            return [scrub(v, key) for v in value]
        lowered = key.lower()
        if value and (lowered in _SECRET_NAMES or lowered.endswith(_SECRET_SUFFIXES)):
            return "***"
        return value

    return scrub(settings.model_dump(mode="json"))
