"""``openmobile llm check`` and ``openmobile costs`` end to end through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.config import load_config
from openmobile_core.llm import ModelClient, resolve_api_keys
from openmobile_core.llm.prompts.functionality_extraction import FUNCTIONALITY_EXTRACTION, AnnotationInput
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.store import Store
from tests.fakes.llm import FAST_RETRY, elements_reply, scores_reply
from tests.fakes.openai_server import FakeOpenAIServer
from tests.unit.test_llm_offline import CONTACTS_XML

pytestmark = pytest.mark.network
runner = CliRunner()


def _route(request):
    return (
        elements_reply(request)
        if "GUI screenshot analysis expert" in request.text()
        else scores_reply(request)
    )


def _write_config(tmp_path: Path, data_dir: Path, base_url: str) -> Path:
    models = {
        "judge": {"model": "openai/gpt-4o-mini", "api_base": base_url, "api_key_env": "CLI_TEST_KEY"},
        "generator": {"model": "openai/self-hosted-qwen", "api_base": base_url},
    }
    path = tmp_path / "openmobile.yaml"
    path.write_text(yaml.safe_dump({"data_dir": str(data_dir), "models": models}))
    return path


def test_llm_check_reports_model_latency_and_cost(tmp_path, data_dir):
    with FakeOpenAIServer() as server:
        config = _write_config(tmp_path, data_dir, server.base_url)
        result = runner.invoke(
            app,
            ["llm", "check", "--role", "judge", "-c", str(config), "--json"],
            env={"CLI_TEST_KEY": "k-123456"},
        )
        assert result.exit_code == 0, result.output
        payload = json.loads(result.output)
        assert payload["model"] == "openai/gpt-4o-mini" and payload["ok"] is True and payload["cost_usd"] > 0
        assert payload["latency_s"] > 0 and len(server.requests) == 1
        text = runner.invoke(app, ["llm", "check", "--role", "generator", "-c", str(config)])
        assert text.exit_code == 0 and "self-hosted-qwen" in text.output and "unknown" in text.output
        assert server.requests[-1].headers["authorization"] == "Bearer EMPTY"  # never a provider env key
        offline = runner.invoke(app, ["llm", "check", "--role", "annotator", "-c", str(config)])
        assert offline.exit_code == 0 and "offline" in offline.output
        missing = runner.invoke(
            app, ["llm", "check", "--role", "judge", "-c", str(config)], env={"CLI_TEST_KEY": ""}
        )
        assert missing.exit_code == 2 and "CLI_TEST_KEY" in missing.output


def test_costs_shows_tokens_and_cost_per_role_and_model(tmp_path, data_dir):
    with FakeOpenAIServer(_route) as server:
        config = _write_config(tmp_path, data_dir, server.base_url)
        settings = load_config(config, env={})
        keys = resolve_api_keys(settings.models, {"CLI_TEST_KEY": "k-123456"})
        with Store(settings.data_dir) as store:
            client = ModelClient(
                settings.models, store=store, api_keys=keys, run_id="run-a", retry=FAST_RETRY
            )
            client.map(
                TASK_SCORING, [ScoringInput("Clock", f"Set alarm number {i} for 7 AM") for i in range(3)]
            )
            client.run(TASK_SCORING, ScoringInput("Clock", "Rate this on the generator"), role="generator")
            client.run(
                FUNCTIONALITY_EXTRACTION, AnnotationInput("Contacts", b"png", CONTACTS_XML, "Contacts")
            )
            client.bind(run_id="run-b").run(TASK_SCORING, ScoringInput("Clock", "Another run's task"))

    result = runner.invoke(app, ["costs", "--run", "run-a", "--json", "-c", str(config)])
    assert result.exit_code == 0, result.output
    rows = {(r["role"], r["model"]): r for r in json.loads(result.output)["rows"]}
    assert set(rows) == {
        ("judge", "openai/gpt-4o-mini"),
        ("generator", "openai/self-hosted-qwen"),
        ("annotator", "offline:tree-annotator"),
    }
    judge = rows[("judge", "openai/gpt-4o-mini")]
    assert (judge["calls"], judge["tokens_in"], judge["tokens_out"]) == (3, 33, 21) and judge["cost_usd"] > 0
    generator = rows[("generator", "openai/self-hosted-qwen")]
    assert generator["cost_usd"] is None and generator["unpriced_calls"] == 1 and generator["tokens_in"] == 11
    assert rows[("annotator", "offline:tree-annotator")]["cost_usd"] == 0.0

    everything = json.loads(runner.invoke(app, ["costs", "--json", "-c", str(config)]).output)
    judge_all = next(r for r in everything["rows"] if r["role"] == "judge")
    assert judge_all["calls"] == 4

    table = runner.invoke(app, ["costs", "--run", "run-a", "-c", str(config)], env={"COLUMNS": "200"})
    assert table.exit_code == 0
    for needle in ("judge", "generator", "annotator", "gpt-4o-mini", "unknown", "total"):
        assert needle in table.output
    assert (
        "no model calls recorded" in runner.invoke(app, ["costs", "--run", "nope", "-c", str(config)]).output
    )
