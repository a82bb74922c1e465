"""The real ``adb`` binary (Debian's ``adb`` package) against the fake adb server.

The other contract tests drive the server with adbutils/uiautomator2; this one checks that the
command-line client people actually type works too: ``devices``, ``shell`` (exit status and
effect), ``exec-out screencap -p`` (the exact PNG bytes), ``push`` then ``pull`` (the same bytes,
files and a directory), ``ls`` and a stat of a missing path. The client picks its sync protocol
from the advertised features (``stat_v2`` → ``STA2``), so a feature advertised but not served
fails here. Skipped when ``adb`` is not on PATH (``.ci/run`` installs it on CI).
"""

from __future__ import annotations

import io
import os
import random
import shutil
import socket
import subprocess

import pytest
from PIL import Image

from openmobile_core.sim.adb.server import FakeAdbServer, sim_androids

pytestmark = pytest.mark.network
ADB = shutil.which("adb")
SERIAL = "emulator-5556"  # the second emulator: every command must be routed by serial
SETTINGS = "com.android.settings"


@pytest.fixture()
def server():
    if ADB is None:
        pytest.skip("the adb binary is not on PATH (apt-get install -y adb)")
    fake = FakeAdbServer(sim_androids(2, seed=11)).start()
    yield fake
    fake.stop()
    # An adb client that found no server starts a real one on the port: make that loud.
    try:
        with socket.create_connection(("127.0.0.1", fake.port), timeout=0.5) as sock:
            sock.sendall(b"0009host:kill")
    except OSError:
        return
    pytest.fail(f"a real adb server was started on port {fake.port}")


@pytest.fixture()
def adb(server, tmp_path):
    env = {**os.environ, "ANDROID_ADB_SERVER_PORT": str(server.port), "HOME": str(tmp_path)}
    for name in ("ANDROID_SERIAL", "ADB_SERVER_SOCKET", "ANDROID_ADB_SERVER_ADDRESS"):
        env.pop(name, None)  # each would point the client elsewhere

    def run(
        *args: str, serial: str | None = SERIAL, check: bool = True
    ) -> subprocess.CompletedProcess[bytes]:
        command = [ADB, *(["-s", serial] if serial else []), *args]
        done = subprocess.run(command, env=env, capture_output=True, timeout=30, cwd=tmp_path)
        if check and done.returncode != 0:
            raise AssertionError(
                f"{command} exited {done.returncode}: {done.stderr.decode(errors='replace')}"
            )
        return done

    return run


def test_devices_lists_every_simulated_emulator(adb):
    out = adb("devices", serial=None).stdout.decode()
    assert out.splitlines()[1:3] == ["emulator-5554\tdevice", "emulator-5556\tdevice"]


def test_shell_returns_output_and_exit_status_and_acts_on_the_phone(adb, server):
    assert adb("shell", "getprop", "ro.serialno").stdout == b"emulator-5556\n"
    assert adb("shell", "false", check=False).returncode == 1
    adb("shell", "monkey", "-p", SETTINGS, "-c", "android.intent.category.LAUNCHER", "1")
    assert server.devices[SERIAL].phone.foreground()[0] == SETTINGS
    assert server.devices["emulator-5554"].phone.foreground()[0] != SETTINGS


def test_exec_out_screencap_is_the_screen_png(adb, server):
    png = adb("exec-out", "screencap", "-p").stdout
    device = server.devices[SERIAL]
    with device.lock:
        expected = device.phone.screenshot()
    assert png == expected
    assert Image.open(io.BytesIO(png)).size == device.size


def test_push_then_pull_gives_the_same_bytes(adb, server, tmp_path):
    payload = random.Random(3).randbytes(200_000)  # > 3 sync chunks of 64 KiB
    local = tmp_path / "payload.bin"
    local.write_bytes(payload)
    adb("push", str(local), "/sdcard/Download/payload.bin")
    assert server.devices[SERIAL].read("/sdcard/Download/payload.bin") == payload
    assert server.devices["emulator-5554"].read("/sdcard/Download/payload.bin") is None
    adb("pull", "/sdcard/Download/payload.bin", str(tmp_path / "back.bin"))
    assert (tmp_path / "back.bin").read_bytes() == payload
    # A push into a directory keeps the file's name (the client stats the target first).
    adb("push", str(local), "/sdcard/")
    assert server.devices[SERIAL].read("/sdcard/payload.bin") == payload


def test_push_and_pull_a_directory(adb, tmp_path):
    tree = tmp_path / "notes"
    (tree / "sub").mkdir(parents=True)
    (tree / "a.md").write_text("# a\n")
    (tree / "sub" / "b.md").write_text("# b\n")
    adb("push", str(tree), "/sdcard/")
    out = tmp_path / "out"
    out.mkdir()
    adb("pull", "/sdcard/notes", str(out))
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == [
        "notes",
        "notes/a.md",
        "notes/sub",
        "notes/sub/b.md",
    ]
    assert (out / "notes" / "sub" / "b.md").read_text() == "# b\n"


def test_ls_and_stat_of_a_path(adb, tmp_path):
    local = tmp_path / "f.txt"
    local.write_bytes(b"12345")
    os.utime(local, (1_700_000_000, 1_700_000_000))
    adb("push", str(local), "/sdcard/docs/f.txt")

    def ls(path: str) -> dict[str, list[str]]:
        lines = adb("ls", path).stdout.decode().splitlines()
        return {line.split()[-1]: line.split()[:3] for line in lines}

    # mode (a regular 0644 file), size and the pushed mtime, in hex as adb prints them
    assert ls("/sdcard/docs") == {"f.txt": ["000081a4", "00000005", f"{1_700_000_000:08x}"]}
    assert int(ls("/sdcard")["docs"][0], 16) & 0o170000 == 0o040000  # a directory
    missing = adb("pull", "/sdcard/nope.txt", str(tmp_path / "nope.txt"), check=False)
    # STA2 answers ENOENT; the client reports it (on stdout in adb 29, on stderr in later ones)
    assert missing.returncode != 0 and b"No such file or directory" in missing.stdout + missing.stderr
    assert not (tmp_path / "nope.txt").exists()


def test_what_the_simulated_device_lacks_is_refused_not_faked(adb, server, tmp_path):
    apk = tmp_path / "app.apk"
    apk.write_bytes(b"not really an apk")
    install = adb("install", str(apk), check=False)
    assert install.returncode != 0 and b"cannot install packages" in install.stdout + install.stderr
    assert not any(p.endswith("app.apk") for p in server.devices[SERIAL].files)  # the push was cleaned up
    forward = adb("forward", "tcp:7000", "tcp:9008", check=False)
    assert forward.returncode != 0 and b"not supported" in forward.stdout + forward.stderr
