"""What every flow does first: process-wide settings, and the run (its one seed) that it continues."""

from __future__ import annotations

import os
from typing import Any

from openmobile_core.config import ROLES, Settings, load_config
from openmobile_core.errors import ConfigError
from openmobile_core.llm.transport import LOCAL_COST_MAP_ENV, configure_litellm
from openmobile_core.memory.embed import LITELLM_PREFIX
from openmobile_core.store.runs import RunRepo, validate_run_name
from tasks.runtime import store_for


def flow_settings(config: dict[str, Any] | None) -> Settings:
    """The settings a flow runs with: ``config`` (the effective configuration the CLI read, as JSON
    data), or, for a flow run that a deployment started (``config`` None), this host's own
    configuration: ``OPENMOBILE_CONFIG`` or ``./openmobile.yaml`` with ``OPENMOBILE_…`` variables, as
    the CLI would read it on this host."""
    if config is not None:
        return Settings.model_validate(config)
    return load_config(None, {}, env=os.environ)


def uses_litellm(settings: Settings) -> bool:
    """Whether any configured model (a role, or the embedding model) goes through litellm."""
    roles = any(not settings.models.role(r).is_offline for r in ROLES)
    return roles or settings.memory.embedding_model.startswith(LITELLM_PREFIX)


def configure_process(settings: Settings) -> None:
    """The entry's process-wide settings: litellm's (only when a model uses it: importing it takes
    seconds), with its cost map pinned to the one it ships (an explicit environment setting wins)."""
    if uses_litellm(settings):
        os.environ.setdefault(*LOCAL_COST_MAP_ENV)
        configure_litellm()


def run_settings(settings: Settings, run: str, seed: int | None, *, must_exist: bool = False) -> Settings:
    """``settings`` with the seed of ``run``: a run has one seed, recorded when it is created.

    ``seed`` is the seed asked for explicitly (``--seed``, ``seed:`` in the file, ``OPENMOBILE_SEED``),
    ``None`` when nobody asked. For a new run it defaults to ``settings.seed``; an existing run keeps
    its own, and asking for another is a ``ConfigError`` raised before any work starts."""
    validate_run_name(run)
    recorded = RunRepo(store_for(settings.data_dir)).get_run(run)
    if recorded is None:
        if must_exist:
            raise ConfigError(f"no run {run!r} in {settings.data_dir}: explore it first")
        return settings if seed is None else settings.with_overrides({"seed": seed})
    if recorded["seed"] is None:
        return settings if seed is None else settings.with_overrides({"seed": seed})
    if seed is not None and seed != recorded["seed"]:
        raise ConfigError(
            f"run {run!r} was created with seed {recorded['seed']}; seed {seed} conflicts (drop it from "
            "--seed, the config file or OPENMOBILE_SEED to continue the run, or start a new one with --run NAME)"
        )
    return settings.model_copy(update={"seed": int(recorded["seed"])})
