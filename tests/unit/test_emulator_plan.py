"""deploy/emulators: the commands that start AndroidWorld emulators (no emulator here: commands only)."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PLAN = ROOT / "deploy" / "emulators" / "plan.py"
SCRIPT = ROOT / "deploy" / "emulators" / "start_emulators.sh"


def _plan():
    spec = importlib.util.spec_from_file_location("emulator_plan", PLAN)
    module = importlib.util.module_from_spec(spec)
    sys.modules["emulator_plan"] = module
    spec.loader.exec_module(module)
    return module


def test_ports_serials_and_commands():
    plan = _plan()
    ems = plan.emulators(3)
    assert [e.serial for e in ems] == ["emulator-5554", "emulator-5556", "emulator-5558"]
    assert [e.adb_port for e in ems] == [5555, 5557, 5559]
    assert [e.grpc_port for e in ems] == [8554, 8555, 8556]
    argv = plan.start_command(ems[1], read_only=True)
    assert argv[:3] == ["emulator", "-avd", "AndroidWorldAvd"]
    for flag in ("-no-window", "-no-snapshot", "-read-only"):
        assert flag in argv
    assert argv[argv.index("-port") + 1] == "5556" and argv[argv.index("-grpc") + 1] == "8555"
    assert plan.boot_probe(ems[2]) == [
        "adb", "-s", "emulator-5558", "wait-for-device", "shell", "getprop", "sys.boot_completed",
    ]  # fmt: skip
    assert plan.pool_spec(ems) == "adb:emulator-5554,emulator-5556,emulator-5558"


def test_bad_counts_and_ports_are_refused():
    plan = _plan()
    for count, base in ((0, 5554), (1, 5555), (1, 5000), (70, 5554)):
        with pytest.raises(ValueError):
            plan.emulators(count, base)


def test_one_emulator_is_writable_and_the_cli_prints_every_command(capsys):
    plan = _plan()
    assert plan.main(["--count", "1", "--emit", "start"]) == 0
    assert "-read-only" not in capsys.readouterr().out
    plan.main(["--count", "2", "--avd", "MyAvd", "--extra", "-memory 4096", "--emit", "all"])
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2 + 2 + 2 + 1
    assert lines[0].startswith("emulator -avd MyAvd ") and lines[0].endswith("-read-only -memory 4096")
    assert lines[-1] == "adb:emulator-5554,emulator-5556"


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_the_script_dry_run_prints_the_plan():
    subprocess.run(["bash", "-n", str(SCRIPT)], check=True)
    out = subprocess.run(
        ["bash", str(SCRIPT), "--count", "2", "--dry-run"],
        check=True,
        capture_output=True,
        text=True,
        env={"PATH": "/usr/bin:/bin", "PYTHON": sys.executable},
    ).stdout
    assert (
        out
        == subprocess.run(
            [sys.executable, str(PLAN), "--count", "2", "--emit", "all"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    )
