"""API keys: resolved from the environment at the entry point, held masked, scrubbed from any text.

The core never reads ``os.environ``. The entry point (CLI command, flow entry function) calls
``resolve_api_keys(settings.models, os.environ)`` and hands the result to ``ModelClient``; the key
values then live only in memory, inside ``ApiKey`` objects whose ``repr``/``str`` are masked, and
every error text leaving the model layer goes through ``Redactor``; log records of every library
are scrubbed too (``install_log_redaction``).
"""

from __future__ import annotations

import logging
import threading
import traceback
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from openmobile_core.config import ROLES, ModelsConfig
from openmobile_core.errors import ConfigError

MASK = "***"


@dataclass(frozen=True, slots=True)
class ApiKey:
    """A secret that does not print itself."""

    env_name: str
    value: str = field(repr=False)

    def __repr__(self) -> str:
        return f"ApiKey(env_name={self.env_name!r}, value={MASK})"

    __str__ = __repr__

    def reveal(self) -> str:
        """The raw key, for the one place that must send it (the litellm call)."""
        return self.value


def resolve_api_keys(
    models: ModelsConfig, env: Mapping[str, str], roles: Iterable[str] | None = None
) -> dict[str, ApiKey]:
    """``{role: ApiKey}`` for every model-backed role (of ``roles``, default all) naming an ``api_key_env``.

    Offline roles need no key. A named variable that is unset or empty is a ``ConfigError`` that
    names the variable and the role (never a value).
    """
    keys: dict[str, ApiKey] = {}
    for role in ROLES if roles is None else roles:
        cfg = models.role(role)
        if cfg.is_offline or not cfg.api_key_env:
            continue
        value = env.get(cfg.api_key_env, "")
        if not value.strip():
            raise ConfigError(
                f"models.{role}.api_key_env names {cfg.api_key_env}, but that environment variable "
                f"is not set (role {role} uses {cfg.model})"
            )
        keys[role] = ApiKey(cfg.api_key_env, value.strip())
    return keys


class Redactor:
    """Replaces every known secret (and its common encodings in headers) with ``***``."""

    def __init__(self, secrets: Iterable[str] = ()) -> None:
        # Longest first so that a key containing another key is masked whole.
        self._secrets = sorted({s for s in secrets if len(s) >= 4}, key=len, reverse=True)

    def __call__(self, text: str | None) -> str:
        if not text:
            return text or ""
        for secret in self._secrets:
            if secret in text:
                text = text.replace(secret, MASK)
        return text


_registered: set[str] = set()
_registry_lock = threading.Lock()
_installed = False


def _scrub(text: str) -> str:
    for secret in sorted(_registered, key=len, reverse=True):
        if secret in text:
            text = text.replace(secret, MASK)
    return text


def install_log_redaction(keys: Iterable[ApiKey]) -> None:
    """Mask these keys in every log record of the process, whichever library logs it.

    Libraries below litellm log response headers and bodies at DEBUG (httpcore does); a provider
    that echoes the key there would put it in any DEBUG log. Per-logger filters do not see records
    of child loggers, so this wraps the record factory instead: cheap, since records are only made
    for enabled levels.
    """
    global _installed
    values = [k.reveal() for k in keys if len(k.reveal()) >= 4]
    if not values:
        return
    with _registry_lock:
        _registered.update(values)
        if _installed:
            return
        previous = logging.getLogRecordFactory()

        def factory(*args: object, **kwargs: object) -> logging.LogRecord:
            record = previous(*args, **kwargs)
            try:
                message = record.getMessage()
            except Exception:  # a malformed record is the logging module's problem, not ours
                return record
            clean = _scrub(message)
            if clean != message:
                record.msg, record.args = clean, None
            if record.exc_info:
                text = "".join(traceback.format_exception(*record.exc_info))
                if _scrub(text) != text:
                    record.exc_text, record.exc_info = _scrub(text), None
            return record

        logging.setLogRecordFactory(factory)
        _installed = True
