"""The CLI entry: bad input refused before any flow starts, tables that never cut an identifier,
and one way to read the adb server port."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from rich.console import Console
from rich.table import Table
from typer.testing import CliRunner

from openmobile_cli.context import print_table
from openmobile_cli.main import app
from openmobile_core.config import load_config
from openmobile_core.store import Store
from openmobile_core.store.runs import RunRepo
from tasks.runtime import close_all

runner = CliRunner()
LONG = "com.google.android.apps.messaging.very.long.package.name"


@pytest.fixture(autouse=True)
def _fresh_runtime():
    yield
    close_all()


def _no_flow_ran(data_dir: Path, output: str) -> None:
    # A flow that started would have created the run's store and printed Prefect's banner/traceback.
    assert not (data_dir / "openmobile.duckdb").exists()
    assert "Traceback" not in output and "Flow run" not in output and "flow run" not in output


def test_bad_run_name_is_refused_before_any_flow(tmp_path):
    data_dir = tmp_path / "data"
    result = runner.invoke(app, ["--data-dir", str(data_dir), "explore", "--run", "../etc"])
    assert result.exit_code == 2, result.output
    assert "bad run name '../etc'" in result.output
    _no_flow_ran(data_dir, result.output)
    result = runner.invoke(app, ["--data-dir", str(data_dir), "run", "--run", "a b"])
    assert result.exit_code == 2 and "bad run name 'a b'" in result.output
    _no_flow_ran(data_dir, result.output)


def test_unknown_app_is_refused_listing_the_known_ones(tmp_path):
    data_dir = tmp_path / "data"
    result = runner.invoke(
        app, ["--data-dir", str(data_dir), "explore", "--run", "r1", "--apps", "com.nope,org.tasks"]
    )
    assert result.exit_code == 2, result.output
    flat = " ".join(result.output.split())
    assert "unknown app(s) com.nope" in flat and "com.android.settings" in flat and "org.tasks" in flat
    assert "rerun --failed" not in flat
    _no_flow_ran(data_dir, result.output)


def test_conflicting_seed_is_refused_before_any_flow(tmp_path):
    data_dir = tmp_path / "data"
    with Store(data_dir) as store:
        RunRepo(store).ensure_run("r1", {}, seed=7)
    for command in (
        ["explore", "--run", "r1"],
        ["rerun", "--failed", "--run", "r1"],
        ["memory", "--run", "r1"],
    ):
        result = runner.invoke(app, ["--data-dir", str(data_dir), "--seed", "3", *command])
        assert result.exit_code == 2, (command, result.output)
        assert "created with seed 7; seed 3 conflicts" in " ".join(result.output.split()), result.output
        close_all()
    with Store(data_dir) as store:
        assert store.count("shards") == 0 and RunRepo(store).get_run("r1")["seed"] == 7


def test_status_table_in_a_pipe_keeps_whole_package_names(tmp_path):
    data_dir = tmp_path / "data"
    with Store(data_dir) as store:
        runs = RunRepo(store)
        runs.ensure_run("run-with-a-long-name-2026", {}, 0)
        for app_name in (LONG, LONG + ".debug"):
            runs.mark_failed(
                runs.ensure_shard("run-with-a-long-name-2026", "explore", app_name),
                "DeviceDisconnectedError: adb connection to emulator-5554 lost while dumping the hierarchy",
            )
    result = runner.invoke(app, ["--data-dir", str(data_dir), "status"])
    assert result.exit_code == 0, result.output
    assert "…" not in result.output
    lines = result.output.splitlines()
    assert any(LONG + " " in line for line in lines) and any(LONG + ".debug" in line for line in lines)
    assert any("run-with-a-long-name-2026" in line for line in lines)


def test_print_table_off_a_terminal_widens_instead_of_cutting():
    table = Table(title="shards")
    table.add_column("app", no_wrap=True)
    table.add_column("status")
    table.add_row(LONG, "done")
    buf = io.StringIO()
    out = Console(file=buf, width=40)  # not a terminal, like CI logs
    print_table(table, out)
    assert LONG in buf.getvalue() and "…" not in buf.getvalue()
    assert out.width == 40  # the console is left as it was
    tty = Console(file=io.StringIO(), width=30, force_terminal=True)
    print_table(table, tty)
    text = tty.file.getvalue()
    assert (
        "…" not in text and "".join(ch for ch in text if ch.isalnum() or ch == ".").count("com.google") == 1
    )


def test_adb_port_from_adbs_own_variable_and_ours_wins():
    assert load_config(None, {}, env={}).devices.adb_port == 5037
    assert load_config(None, {}, env={"ANDROID_ADB_SERVER_PORT": "5099"}).devices.adb_port == 5099
    both = {"ANDROID_ADB_SERVER_PORT": "5099", "OPENMOBILE_DEVICES__ADB_PORT": "6001"}
    assert load_config(None, {}, env=both).devices.adb_port == 6001
    assert load_config(None, {"devices.adb_port": 7001}, env=both).devices.adb_port == 7001


def test_every_command_reads_the_adb_port_from_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("ANDROID_ADB_SERVER_PORT", "5099")
    result = runner.invoke(app, ["--data-dir", str(tmp_path), "config", "show", "--json"])
    assert result.exit_code == 0 and json.loads(result.output)["devices"]["adb_port"] == 5099
    monkeypatch.setenv("ANDROID_ADB_SERVER_PORT", "not-a-port")
    result = runner.invoke(app, ["--data-dir", str(tmp_path), "explore", "--devices", "adb:auto"])
    assert result.exit_code == 2 and "devices.adb_port" in result.output


def test_devices_command_honours_the_adb_port_variable(monkeypatch):
    import adbutils._adb

    from openmobile_core.sim.adb.server import FakeAdbServer, sim_androids

    monkeypatch.setattr(adbutils._adb, "adb_path", lambda *a, **k: pytest.fail("tried a real adb"))
    server = FakeAdbServer(sim_androids(1, seed=3)).start()
    try:
        monkeypatch.setenv("ANDROID_ADB_SERVER_PORT", str(server.port))
        result = runner.invoke(app, ["devices", "--devices", "adb:auto", "--json"])
    finally:
        server.stop()
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert [d["serial"] for d in report["devices"]] == ["emulator-5554"] and report["size"] == 1
