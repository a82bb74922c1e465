"""Configuration: paper defaults, precedence, clear errors with exit code 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.config import load_config, redacted
from openmobile_core.errors import ConfigError
from openmobile_core.store import Store

runner = CliRunner()


def test_defaults_are_the_papers():
    s = load_config(None, {}, env={})
    assert s.explore.steps == 10 and s.explore.element_weight == 10 and s.explore.scroll_weight == 3
    assert s.explore.long_press_ratio == pytest.approx(0.1)
    assert s.memory.phash_size == 16 and s.memory.similarity_threshold == 0.95
    assert s.memory.diversity_threshold == 0.8 and s.memory.long_term_k == 30
    assert s.synthesis.cap_per_app == 100 and s.synthesis.min_clarity == 4
    assert s.rollout.max_steps == 30 and s.rollout.max_interventions == 2 and s.rollout.min_expert_steps == 3
    assert all(s.models.role(r).is_offline for r in ("annotator", "expert", "learner"))


def test_precedence_file_env_flags(tmp_path: Path):
    cfg = tmp_path / "openmobile.yaml"
    cfg.write_text("explore:\n  steps: 12\n  sessions_per_app: 3\nseed: 5\n")
    s = load_config(cfg, {}, env={})
    assert (s.explore.steps, s.explore.sessions_per_app, s.seed) == (12, 3, 5)
    s = load_config(cfg, {}, env={"OPENMOBILE_EXPLORE__STEPS": "20"})
    assert (s.explore.steps, s.explore.sessions_per_app) == (20, 3)
    s = load_config(cfg, {"explore.steps": 7, "seed": None}, env={"OPENMOBILE_EXPLORE__STEPS": "20"})
    assert (s.explore.steps, s.seed) == (7, 5)


def test_bad_file_value_names_file_and_key(tmp_path: Path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("explore:\n  steps: -3\n")
    with pytest.raises(ConfigError) as info:
        load_config(cfg, {}, env={})
    assert str(cfg) in str(info.value) and "explore.steps" in str(info.value)


def test_unknown_key_and_bad_yaml(tmp_path: Path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("memory:\n  treshold: 0.9\n")
    with pytest.raises(ConfigError, match=r"memory\.treshold: unknown key"):
        load_config(cfg, {}, env={})
    cfg.write_text("explore: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(cfg, {}, env={})
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "missing.yaml", {}, env={})


def test_cli_bad_config_exits_2_naming_the_key(tmp_path: Path):
    cfg = tmp_path / "openmobile.yaml"
    cfg.write_text("devices:\n  spec: floppy:3\n")
    result = runner.invoke(app, ["--config", str(cfg), "config", "show"])
    assert result.exit_code == 2
    unwrapped = "".join(result.output.split())  # rich wraps a long path at the terminal's width
    assert "devices.spec" in result.output and str(cfg) in unwrapped


def test_cli_bad_env_value_exits_2(tmp_path: Path, monkeypatch):
    monkeypatch.setenv("OPENMOBILE_MEMORY__SIMILARITY_THRESHOLD", "lots")
    result = runner.invoke(app, ["--data-dir", str(tmp_path), "config", "show"])
    assert result.exit_code == 2
    assert "memory.similarity_threshold" in result.output


def test_bad_env_value_is_not_blamed_on_the_file(tmp_path: Path):
    cfg = tmp_path / "ok.yaml"
    cfg.write_text("explore:\n  steps: 5\n")
    with pytest.raises(ConfigError) as info:
        load_config(cfg, {}, env={"OPENMOBILE_MEMORY__SIMILARITY_THRESHOLD": "lots"})
    assert "memory.similarity_threshold" in str(info.value) and str(cfg) not in str(info.value)


def test_config_show_redacts_secrets(tmp_path: Path):
    cfg = tmp_path / "openmobile.yaml"
    cfg.write_text(
        "models:\n  annotator:\n    model: openai/qwen3-vl\n    api_base: http://127.0.0.1:8000/v1\n"
        "    api_key_env: MY_KEY\n"
    )
    result = runner.invoke(app, ["--config", str(cfg), "config", "show", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["models"]["annotator"]["model"] == "openai/qwen3-vl"
    assert data["models"]["annotator"]["api_key_env"] == "MY_KEY"  # a name, not a secret
    assert data["models"]["annotator"]["max_tokens"] == 4096  # not a secret either
    assert redacted(load_config(None, {}, env={}))["explore"]["steps"] == 10


def test_status_json_on_empty_store_prints_empty_list(tmp_path: Path):
    # A data dir that does not exist is refused (and not created: status only reads) ...
    result = runner.invoke(app, ["status", "--json", "--data-dir", str(tmp_path / "fresh")])
    assert result.exit_code == 2 and "no openmobile data in" in result.output, result.output
    assert not (tmp_path / "fresh").exists()
    # ... an existing store without shards is an empty list.
    Store(tmp_path / "empty").close()
    result = runner.invoke(app, ["status", "--json", "--data-dir", str(tmp_path / "empty")])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output) == []
