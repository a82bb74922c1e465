"""Bad inputs (issue 17 item 3): each refused with a clear message (and, at the CLI, a non-zero exit code),
and nothing written: the data dir is compared file by file before and after."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from pydantic import ValidationError
from typer.testing import CliRunner

from openmobile_cli.main import app
from openmobile_core.config import DevicesConfig, ExploreConfig, SimConfig, check_package, check_run_name
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import (
    ConfigError,
    HierarchyParseError,
    HierarchyTooLargeError,
    ImageDecodeError,
    StoreError,
)
from openmobile_core.explore.observe import observe
from openmobile_core.explore.shard import explore_app
from openmobile_core.explore.text import RoleTextSource
from openmobile_core.export.official import import_official
from openmobile_core.export.options import ExportOptions
from openmobile_core.export.run import export_run
from openmobile_core.llm.offline.text_input import HintTextInput
from openmobile_core.rollout.episode import observe as rollout_observe
from openmobile_core.store import Store
from openmobile_core.store.exploration import ExplorationRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.store.schema import LATEST_VERSION
from openmobile_core.ui.hierarchy import checked_hierarchy, parse_hierarchy
from openmobile_core.ui.png import check_png
from tasks.runtime import close_all
from tests.unit.export_helpers import Played, _ok, play

ROOT = Path(__file__).resolve().parents[2]
TASKS = "org.tasks"
TEXT = RoleTextSource(lambda req: HintTextInput().run(req).text)
RTL = "קנה חלב ולחם · اشترِ خبزًا"  # Hebrew, a middle dot, Arabic with a diacritic
BAD_NAMES = ["../x", "a;rm", "a/b", "", "x" * 300, "$(id)", "a b"]
runner = CliRunner()


@pytest.fixture(autouse=True)
def _fresh_runtime():
    yield
    close_all()


def tree(root: Path) -> dict[str, str]:
    """Every file and folder under ``root`` → its content hash ('dir' for folders); {} when absent."""
    if not root.exists():
        return {}
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        out[rel] = "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def cli(*args: str, env: dict[str, str] | None = None):
    return runner.invoke(app, list(args), env=env)


def flat(text: str) -> str:
    return " ".join(text.split())


# --- screenshots ------------------------------------------------------------------------------------
class CutScreenDevice(SimDevice):
    """A phone whose screencap arrives cut off (or with a flipped byte): the fake a real adb gives."""

    def __init__(self, mode: str) -> None:
        super().__init__("sim-cut", seed=0)
        self.mode = mode

    def screenshot(self) -> bytes:
        png = super().screenshot()
        if self.mode == "truncated":
            return png[: len(png) * 2 // 3]
        flipped = bytearray(png)
        flipped[len(png) // 2] ^= 0xFF
        return bytes(flipped)


@pytest.mark.parametrize(("mode", "message"), [("truncated", "truncated PNG"), ("flipped", "corrupt PNG")])
def test_a_cut_or_corrupt_screenshot_is_refused_before_anything_is_stored(data_dir, mode, message):
    with Store(data_dir) as store:
        before = tree(data_dir)
        with pytest.raises(ImageDecodeError, match=message):
            explore_app(
                store, CutScreenDevice(mode), run_id="r1", app=TASKS, session_indices=[0],
                run_seed=0, cfg=ExploreConfig(steps=2), text=TEXT,
            )  # fmt: skip
        with pytest.raises(ImageDecodeError, match=f"sim-cut: screenshot is a {message}"):
            device = CutScreenDevice(mode)
            device.launch_app(TASKS)
            rollout_observe(device, store.blobs, 0, 1.0)
        assert store.count("sessions") == 0 and store.count("observations") == 0
        assert not list((data_dir / "blobs").rglob("*.*"))  # no screenshot, no hierarchy blob
    db = "openmobile.duckdb"
    assert {k for k in tree(data_dir) if not k.startswith(db)} == {k for k in before if not k.startswith(db)}
    # The check itself: a whole PNG passes (its size read from IHDR), any cut fails.
    png = SimDevice().screenshot()
    assert check_png(png) == (1080, 2400)
    for cut in (9, 33, len(png) // 2, len(png) - 1):
        with pytest.raises(ImageDecodeError):
            check_png(png[:cut])


def test_the_official_import_skips_a_truncated_screenshot_and_stores_none(tmp_path, data_dir):
    png = SimDevice().screenshot()
    folder = tmp_path / "official" / "0_Cut"
    folder.mkdir(parents=True)
    reply = (
        "<thinking>\nDone.\n</thinking>\n<tool_call>\n"
        '{"name": "mobile_use", "arguments": {"action": "terminate", "status": "success"}}\n</tool_call>'
    )
    (folder / "result.json").write_text(
        json.dumps({"goal": "g", "trajectory": [{"step": 0, "response": reply, "policy_source": "strong"}]})
    )
    (folder / "screenshot_step0.png").write_bytes(png[:-20])  # IEND cut off: the old check passed it
    with Store(data_dir) as store:
        summary = import_official(store, tmp_path / "official", "imp")
        assert summary.skipped == {"bad_screenshot": 1} and summary.trajectories == 0
        assert "truncated PNG" in summary.problems[0] and "screenshot_step0.png" in summary.problems[0]
        assert store.count("trajectories") == 0 and store.count("steps") == 0
    assert not list((data_dir / "blobs").rglob("*.png"))


# --- hierarchy size, encodings, RTL --------------------------------------------------------------
def test_a_50_mb_hierarchy_is_refused_unparsed_by_a_configured_limit(data_dir):
    assert DevicesConfig().max_hierarchy_bytes == 10_000_000  # documented in docs/reliability
    big = SimDevice(config=SimConfig(hierarchy_padding=50_000_000))
    big.launch_app(TASKS)
    start = time.monotonic()
    with pytest.raises(
        HierarchyTooLargeError, match=r"50,0\d\d,\d\d\d bytes is larger than devices.max_hierarchy_bytes"
    ):
        big.hierarchy()
    with Store(data_dir) as store:
        with pytest.raises(HierarchyTooLargeError) as caught:
            explore_app(
                store, big, run_id="r1", app=TASKS, session_indices=[0], run_seed=0,
                cfg=ExploreConfig(steps=2), text=TEXT,
            )  # fmt: skip
        assert not caught.value.transient  # the same screen gives the same dump: never retried
        assert store.count("sessions") == 0 and store.count("observations") == 0
        assert not list((data_dir / "blobs").rglob("*.*"))
    assert time.monotonic() - start < 60  # refused, not parsed: generous, only a hang fails it
    # The limit is the config's: raised, the same dump is read.
    roomy = SimDevice(config=SimConfig(hierarchy_padding=2_000_000), max_hierarchy_bytes=3_000_000)
    roomy.launch_app(TASKS)
    assert len(parse_hierarchy(roomy.hierarchy())) > 10
    with pytest.raises(HierarchyTooLargeError):
        parse_hierarchy("<hierarchy>" + " " * 200_000 + "</hierarchy>", max_bytes=100_000)
    with pytest.raises(ValidationError, match="max_hierarchy_bytes"):
        DevicesConfig.model_validate({"max_hierarchy_bytes": 10})


def _xml(text: str) -> str:
    return (
        '<?xml version="1.0" encoding="UTF-8"?><hierarchy rotation="0">'
        f'<node index="0" text="{text}" resource-id="t" class="android.widget.TextView" package="org.tasks" '
        'content-desc="" clickable="true" enabled="true" bounds="[0,0][100,100]" /></hierarchy>'
    )


def test_rtl_text_is_kept_and_bad_code_points_are_replaced_or_refused():
    assert parse_hierarchy(_xml(RTL))[0].text == RTL
    # A lone surrogate (a Java string with a broken pair, through JSON) would break the store and the
    # rollout's XML blob (UnicodeEncodeError): replaced by U+FFFD at the device and in the parser.
    broken = _xml("a\udc80b")
    assert parse_hierarchy(broken)[0].text == "a\ufffdb"
    cleaned = checked_hierarchy(broken, 10_000_000)
    assert "\udc80" not in cleaned and cleaned.encode("utf-8")
    # Bytes that are not UTF-8 are malformed XML: a typed error naming the place, not a crash.
    with pytest.raises(HierarchyParseError, match="malformed hierarchy XML"):
        parse_hierarchy(_xml("ab").encode().replace(b"ab", b"a\xff\xfeb"))


def test_rtl_text_end_to_end_typed_stored_and_exported(tmp_path, data_dir):
    # Typed on the phone, it is in the dump and on a readable screenshot.
    device = SimDevice()
    device.launch_app(TASKS)
    elements = parse_hierarchy(device.hierarchy())
    add = next(e for e in elements if "add" in (e.content_desc + e.text + e.resource_id).lower())
    device.tap(*add.bounds.center)
    field = next(e for e in parse_hierarchy(device.hierarchy()) if e.class_name.endswith("EditText"))
    device.tap(*field.bounds.center)
    device.type_text(RTL)
    obs = observe(device, 2.0)
    assert any(RTL in e.text for e in obs.elements), [e.text for e in obs.elements if e.text]
    check_png(obs.screenshot)
    with Store(data_dir) as store:
        # Stored: an exploration of the app whose text source types RTL keeps it in its rows.
        rtl_text = RoleTextSource(lambda req: RTL)
        explore_app(
            store, SimDevice(seed=1), run_id="r1", app=TASKS, session_indices=[0], run_seed=0,
            cfg=ExploreConfig(steps=12), text=rtl_text,
        )  # fmt: skip
        typed = [
            r[0]
            for r in store.cursor()
            .execute("SELECT action FROM transitions WHERE action_type = 'type'")
            .fetchall()
        ]
        hierarchies = [r[0] for r in store.cursor().execute("SELECT hierarchy FROM observations").fetchall()]
        assert typed and all(RTL in t for t in typed), typed
        assert any(RTL in h for h in hierarchies)
        assert ExplorationRepo(store).done_sessions("r1", TASKS)
        # Exported: an instruction and a thought in RTL come out byte-exact in the dataset.
        RunRepo(store).ensure_run("r1", {}, 0)
        played = Played("r1")
        play(
            store, played, app=TASKS, strategy="expert", task="t-rtl", instruction=RTL,
            plan=[("expert", "type", f"אני מקליד: {RTL}"), ("expert", "done", None)], outcome=_ok(),
        )  # fmt: skip
        out = tmp_path / "export"
        export_run(store, "r1", ExportOptions(out=out, validation_fraction=0.0))
    dataset = json.loads((out / "openmobile_train.json").read_text(encoding="utf-8"))
    text = json.dumps(dataset, ensure_ascii=False)
    assert f"The user query: {RTL}" in text and f"אני מקליד: {RTL}" in text


# --- names ------------------------------------------------------------------------------------------
def test_one_name_rule_refuses_paths_shell_words_empty_and_long_names():
    for name in BAD_NAMES:
        with pytest.raises(ConfigError, match="bad run name"):
            check_run_name(name)
        with pytest.raises(ConfigError, match="bad package name"):
            check_package(name)
    assert check_run_name("night-1.v2") == "night-1.v2"
    assert check_package("com.simplemobiletools.calendar.pro") == "com.simplemobiletools.calendar.pro"
    # a long name is shown cut, with its length: the message stays readable
    with pytest.raises(ConfigError, match=r"\(300 characters\)"):
        check_package("x" * 300)


@pytest.mark.parametrize(
    "name",
    [n if n in ("../x", "a;rm", "") else pytest.param(n, marks=pytest.mark.exhaustive) for n in BAD_NAMES],
)
def test_bad_run_names_at_the_cli_write_nothing(tmp_path, name):
    data = tmp_path / "data"
    for command in (["explore", "--run", name], ["run", "--run", name], ["rerun", "--failed", "--run", name]):
        result = cli("--data-dir", str(data), *command)
        assert result.exit_code == 2, (command, result.output)
        assert "bad run name" in flat(result.output) and "Traceback" not in result.output, result.output
        assert not data.exists(), command


@pytest.mark.parametrize("spec", ["sim:1", "adb:emulator-5554"])
def test_bad_package_names_at_the_cli_write_nothing(tmp_path, spec):
    data = tmp_path / "data"
    for name in ("../x", "a;rm", "a/b", "x" * 300):
        result = cli("--data-dir", str(data), "explore", "--run", "r1", "--devices", spec, "--apps", name)
        assert result.exit_code == 2, (name, result.output)
        assert "bad package name" in flat(result.output), result.output
        assert not data.exists()
    result = cli("--data-dir", str(data), "explore", "--run", "r1", "--devices", spec, "--apps", ",")
    assert result.exit_code == 2 and "no app given" in flat(result.output)
    assert not data.exists()


def test_bad_names_as_flow_parameters_are_refused_by_the_same_rule(tmp_path):
    """A flow run started from the UI or the API skips the CLI: the flow checks with the same rule."""
    from flows.explore import explore_flow
    from flows.export import export_flow
    from flows.pipeline import PipelineParams

    data = tmp_path / "data"
    config = {"data_dir": str(data), "devices": {"spec": "adb:emulator-5554"}}
    for name in ("../x", "a;rm", ""):
        with pytest.raises(ConfigError, match="bad run name"):
            explore_flow.fn(run=name, apps=["org.tasks"], config=config)
        with pytest.raises(ConfigError, match="bad run name"):
            export_flow.fn(run=name, config=config)
        with pytest.raises(ConfigError, match="bad package name"):
            explore_flow.fn(run="r1", apps=[name or " x"], config=config)
        # the pipeline's one parameter (the UI's form) says it as a validation error
        with pytest.raises(ValidationError, match="bad run name"):
            PipelineParams(run=name)
        with pytest.raises(ValidationError, match="bad package name"):
            PipelineParams(apps=[name])
    assert not data.exists()


# --- configuration ----------------------------------------------------------------------------------
def test_a_config_with_unknown_keys_or_wrong_types_names_the_key_and_the_file(tmp_path):
    path = tmp_path / "night.yaml"
    path.write_text(
        yaml.safe_dump({"explore": {"stepz": 3, "steps": "many"}, "devices": {"sim": {"crash_rate": 2}}})
    )
    data = tmp_path / "data"
    result = cli("--config", str(path), "--data-dir", str(data), "explore", "--run", "r1")
    assert result.exit_code == 2, result.output
    text = flat(result.output)
    assert f"{path}: explore.stepz: unknown key" in text
    assert f"{path}: explore.steps: Input should be a valid integer" in text
    assert f"{path}: devices.sim.crash_rate: Input should be less than or equal to 1" in text
    assert "Traceback" not in result.output and not data.exists()
    # From the environment: the message says so.
    result = cli("--data-dir", str(data), "status", env={"OPENMOBILE_EXPLORE__STEPS": "ten"})
    assert (
        result.exit_code == 2
        and "environment/flags" in flat(result.output)
        and "explore.steps" in result.output
    )
    # Not YAML, not a mapping: the file named.
    path.write_text("explore: [unclosed")
    assert f"{path}: not valid YAML" in flat(cli("--config", str(path), "status").output)
    path.write_text("- a list\n")
    assert f"{path}: top level must be a mapping" in flat(cli("--config", str(path), "status").output)
    assert not data.exists()


# --- the DuckDB file --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "command",
    [["status"], ["report"], ["tasks"], ["trajectories"], ["costs"], ["analyze", "stats"]],
)
def test_read_only_commands_on_a_missing_data_dir_create_nothing(tmp_path, command):
    for data in (tmp_path / "nowhere", tmp_path / "empty-dir"):
        if data.name == "empty-dir":
            data.mkdir(exist_ok=True)
        result = cli("--data-dir", str(data), *command)
        assert result.exit_code == 2, (command, result.output)
        assert "no openmobile data in" in flat(result.output) and "openmobile.duckdb does not exist" in flat(
            result.output
        )
        assert not (data / "openmobile.duckdb").exists() and tree(data) == {}
    assert not (tmp_path / "nowhere").exists()
    with pytest.raises(StoreError, match="no openmobile data"):
        Store(tmp_path / "nowhere", create=False)
    assert not (tmp_path / "nowhere").exists()


HOLDER = """
import sys, time
from openmobile_core.store import Store
store = Store(sys.argv[1])
print("holding", flush=True)
time.sleep(120)
"""


def test_a_second_writer_is_told_which_pid_holds_the_store(tmp_path):
    data = tmp_path / "data"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(data)], stdout=subprocess.PIPE, text=True, env=env
    )
    try:
        assert holder.stdout.readline().strip() == "holding"
        with pytest.raises(StoreError, match=rf"is in use by pid {holder.pid} \(") as caught:
            Store(data)
        assert caught.value.transient  # the holder finishes: trying later may succeed
        for command in (["status"], ["explore", "--run", "r1", "--apps", TASKS]):
            result = cli("--data-dir", str(data), *command)
            assert result.exit_code == 1, (command, result.output)
            assert f"in use by pid {holder.pid}" in flat(result.output), result.output
            assert "Traceback" not in result.output
            close_all()
    finally:
        holder.kill()
        holder.wait()
    with Store(data) as store:  # the lock went with its holder
        assert store.count("shards") == 0 and store.count("runs") == 0


def test_a_garbage_file_is_not_called_locked(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    (data / "openmobile.duckdb").write_bytes(os.urandom(4096))
    before = tree(data)
    with pytest.raises(StoreError, match="not a valid DuckDB database file") as caught:
        Store(data)
    assert "in use" not in str(caught.value) and not caught.value.transient
    assert tree(data) == before


def test_a_data_dir_from_a_newer_schema_is_refused_untouched(tmp_path):
    data = tmp_path / "data"
    with Store(data) as store:
        store.cursor().execute(
            "INSERT INTO schema_version (version, description) VALUES (?, 'from the future')",
            [LATEST_VERSION + 1],
        )
        store.cursor().execute("CHECKPOINT")
    before, mtime = tree(data), (data / "openmobile.duckdb").stat().st_mtime_ns
    with pytest.raises(StoreError, match=rf"schema version {LATEST_VERSION + 1}, newer than this code"):
        Store(data)
    for command in (["status"], ["explore", "--run", "r1", "--apps", TASKS]):
        result = cli("--data-dir", str(data), *command)
        assert result.exit_code != 0, (command, result.output)
        assert "upgrade openmobile-factory" in flat(result.output) and "The file was not changed" in flat(
            result.output
        )
        close_all()
    assert tree(data) == before and (data / "openmobile.duckdb").stat().st_mtime_ns == mtime


# --- the export dir ---------------------------------------------------------------------------------
def test_an_existing_export_dir_is_refused_and_left_untouched(tmp_path, data_dir):
    with Store(data_dir) as store:
        played = Played("r1")
        RunRepo(store).ensure_run("r1", {}, 0)
        play(
            store, played, app=TASKS, strategy="expert", task="t1", instruction="Add a task",
            plan=[("expert", "click", None), ("expert", "done", None)], outcome=_ok(),
        )  # fmt: skip
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my own files")
    before = tree(out)
    result = cli("--data-dir", str(data_dir), "export", "--run", "r1", "--out", str(out))
    assert result.exit_code == 2, result.output
    assert "exists and is not empty; pass --overwrite" in flat(result.output)
    result = cli("--data-dir", str(data_dir), "export", "--run", "r1", "--out", str(out), "--overwrite")
    assert result.exit_code == 2 and "it holds no export.json, so it is not an earlier export" in flat(
        result.output
    )
    assert tree(out) == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".mine")]  # no temp folder left
