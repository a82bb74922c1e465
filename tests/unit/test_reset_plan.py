"""Episode-reset commands for real devices (built as data; run by U2Device, exercised in the contract suite)."""

from __future__ import annotations

import pytest

from openmobile_core.device import reset_plan as rp
from openmobile_core.errors import ConfigError

PKG = "com.android.settings"


def test_app_data_restore_is_the_androidworld_copy():
    steps = rp.reset_plan("app_data", PKG, "emulator-5554")
    assert [s.argv for s in steps] == [
        ("am", "force-stop", PKG),
        ("rm", "-rf", f"/data/data/{PKG}"),
        ("cp", "-a", f"{rp.SNAPSHOT_ROOT}/{PKG}", f"/data/data/{PKG}"),
        ("restorecon", "-RD", f"/data/data/{PKG}"),
    ]
    assert all(s.where == "shell" for s in steps)
    assert rp.reset_plan("snapshot", PKG, "emulator-5554") == steps  # the same on a real device


def test_saving_and_probing_the_copy():
    assert [s.argv for s in rp.save_app_data(PKG, root="/data/snap")] == [
        ("am", "force-stop", PKG),
        ("rm", "-rf", f"/data/snap/{PKG}"),
        ("mkdir", "-p", "/data/snap"),
        ("cp", "-a", f"/data/data/{PKG}", f"/data/snap/{PKG}"),
    ]
    probe = rp.has_app_data_copy(PKG)
    assert probe.probe and probe.argv == ("test", "-d", f"{rp.SNAPSHOT_ROOT}/{PKG}")


def test_pm_clear_and_emulator_snapshot():
    (step,) = rp.reset_plan("pm_clear", PKG, "emulator-5554")
    assert step.argv == ("pm", "clear", PKG) and step.expect == "Success"
    steps = rp.reset_plan("emulator_snapshot", PKG, "emulator-5556", snapshot_name="clean", adb="/sdk/adb")
    assert steps[0] == rp.Step(
        "host", ("/sdk/adb", "-s", "emulator-5556", "emu", "avd", "snapshot", "load", "clean"), expect="OK"
    )
    assert steps[1].argv == ("/sdk/adb", "-s", "emulator-5556", "wait-for-device")
    assert steps[2].argv == ("getprop", "sys.boot_completed") and steps[2].expect == "1"
    assert rp.emulator_snapshot_save("emulator-5554", "s1")[0].argv[-3:] == ("snapshot", "save", "s1")


@pytest.mark.parametrize(
    "method, package, serial, name",
    [
        ("format_disk", PKG, "emulator-5554", "x"),
        ("app_data", "not a package; rm -rf /", "emulator-5554", "x"),
        ("app_data", "../../system", "emulator-5554", "x"),
        ("emulator_snapshot", PKG, "R58M12ABCDE", "x"),  # a phone has no emulator console
        ("emulator_snapshot", PKG, "emulator-5554", "bad name"),
    ],
)
def test_refuses_what_it_cannot_do_safely(method, package, serial, name):
    with pytest.raises(ConfigError):
        rp.reset_plan(method, package, serial, snapshot_name=name)
