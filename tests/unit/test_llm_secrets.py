"""A planted API key is sent to the endpoint and appears nowhere else: store file, logs, errors, output."""

from __future__ import annotations

import json
import logging
import secrets
import traceback
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.config import load_config, redacted
from openmobile_core.errors import ConfigError, ModelClientError, ModelOutputError, ModelRateLimitError
from openmobile_core.llm import ModelClient, resolve_api_keys
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.store import Store
from openmobile_core.store.llm_calls import LlmCallRepo
from tests.fakes.llm import FAST_RETRY, scores_reply
from tests.fakes.openai_server import FakeOpenAIServer, Reply

pytestmark = pytest.mark.network

ENV_NAME = "OPENMOBILE_TEST_PLANTED_KEY"  # not OPENMOBILE_-nested config: load_config ignores unknown env


def _echo(status: int, request) -> Reply:
    """A provider that quotes the Authorization header back in its error body, as some do."""
    auth = request.headers.get("authorization") or request.headers.get("Authorization", "")
    return Reply(
        status=status,
        headers={"Retry-After": "0", "x-echo": auth},
        body=json.dumps({"error": {"message": f"Incorrect API key provided: {auth}"}}),
    )


def _config_file(tmp_path: Path, base_url: str, data_dir: Path) -> Path:
    role = {
        "model": "openai/gpt-4o-mini",
        "api_base": base_url,
        "api_key_env": "PLANTED_KEY_VAR",
        "max_retries": 1,
    }
    path = tmp_path / "openmobile.yaml"
    path.write_text(yaml.safe_dump({"data_dir": str(data_dir), "models": {"judge": role, "annotator": role}}))
    return path


def test_planted_key_appears_nowhere(tmp_path, data_dir, caplog, capfd):
    planted = "sk-planted-" + secrets.token_hex(16)
    caplog.set_level(logging.DEBUG)  # every logger, litellm's and httpx's included
    with FakeOpenAIServer(scores_reply) as server:
        settings = load_config(_config_file(tmp_path, server.base_url, data_dir), env={})
        keys = resolve_api_keys(settings.models, {"PLANTED_KEY_VAR": planted})
        assert planted not in repr(keys) and planted not in str(redacted(settings))

        errors: list[BaseException] = []
        with Store(settings.data_dir) as store:
            client = ModelClient(settings.models, store=store, api_keys=keys, run_id="r1", retry=FAST_RETRY)
            assert client.run(TASK_SCORING, ScoringInput("Clock", "Set an alarm for 6 AM daily")).clarity == 4
            for status, error in (
                (401, ModelClientError),
                (400, ModelClientError),
                (429, ModelRateLimitError),
            ):
                server.responder = lambda request, status=status: _echo(status, request)
                with pytest.raises(error) as info:
                    client.run(TASK_SCORING, ScoringInput("Clock", f"Task that fails with {status}"))
                errors.append(info.value)
            server.responder = lambda request: "not json, sorry"
            with pytest.raises(ModelOutputError) as info:
                client.run(
                    TASK_SCORING,
                    ScoringInput("Clock", "A task whose replies never validate"),
                    role="annotator",
                )
            errors.append(info.value)
            rows = LlmCallRepo(store).calls()
            assert any("***" in (r.error or "") for r in rows)  # the echo happened and was masked

        # Sanity: the key really travelled to the endpoint, and the server really echoed it.
        assert all(r.headers.get("authorization") == f"Bearer {planted}" for r in server.requests)

        runner = CliRunner()
        server.responder = lambda request: _echo(401, request)
        cli = runner.invoke(
            app,
            ["llm", "check", "--role", "judge", "--config", str(tmp_path / "openmobile.yaml")],
            env={"PLANTED_KEY_VAR": planted},
        )
        assert cli.exit_code == 1 and "***" in cli.output

    for exc in errors:
        text = "".join(traceback.format_exception(exc)) + repr(exc.__dict__)
        assert planted not in text
        assert exc.__context__ is None or planted not in str(exc.__context__)
    stored = b"".join(p.read_bytes() for p in data_dir.rglob("*") if p.is_file())
    assert stored and planted.encode() not in stored
    assert planted not in caplog.text
    out, err = capfd.readouterr()
    assert planted not in out + err + cli.output


def test_missing_key_variable_is_a_config_error_naming_the_variable_not_a_value(tmp_path, data_dir):
    settings = load_config(_config_file(tmp_path, "http://127.0.0.1:9/v1", data_dir), env={})
    with pytest.raises(ConfigError, match="PLANTED_KEY_VAR"):
        resolve_api_keys(settings.models, {})
    with pytest.raises(ConfigError, match="no key was passed"):
        ModelClient(settings.models).run(TASK_SCORING, ScoringInput("Clock", "Set an alarm for 6 AM"))
    # Offline roles never need one.
    assert resolve_api_keys(settings.models, {"PLANTED_KEY_VAR": "x" * 8}, roles=["generator"]) == {}
