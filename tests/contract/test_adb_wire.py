"""The fake adb server on the wire: the adb host protocol by hand, then the unmodified clients.

The acceptance of the device layer: ``uiautomator2.connect(serial)`` (adbutils' module-level client
reading ``ANDROID_ADB_SERVER_PORT``) against the simulated phones can take a screenshot, dump the
hierarchy, click, type with ``send_keys``, press back/home, start an app and read the current
app — and the phone's state changes accordingly; in process and against ``sim serve`` run as a
separate process.
"""

from __future__ import annotations

import io
import os
import socket
import statistics
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
from PIL import Image

from openmobile_core.sim.adb import shell as adb_shell
from openmobile_core.sim.adb.android import SimAndroid
from openmobile_core.sim.phone import LAUNCHER, Phone

pytestmark = pytest.mark.network
SETTINGS = "com.android.settings"
ROOT = Path(__file__).resolve().parents[2]


def _send(sock: socket.socket, request: str) -> None:
    raw = request.encode()
    sock.sendall(f"{len(raw):04x}".encode() + raw)


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        assert chunk, "connection closed early"
        data += chunk
    return data


def _block(sock: socket.socket) -> str:
    return _recv_exact(sock, int(_recv_exact(sock, 4), 16)).decode()


def _connect(server) -> socket.socket:
    sock = socket.create_connection(("127.0.0.1", server.port), timeout=3)
    return sock


def test_host_protocol_by_hand(fake_adb):
    with _connect(fake_adb) as s:
        _send(s, "host:version")
        assert _recv_exact(s, 4) == b"OKAY" and int(_block(s), 16) >= 41
    with _connect(fake_adb) as s:
        _send(s, "host:devices")
        assert _recv_exact(s, 4) == b"OKAY"
        assert _block(s) == "emulator-5554\tdevice\nemulator-5556\tdevice\n"
    with _connect(fake_adb) as s:
        _send(s, "host:no-such-thing")
        assert _recv_exact(s, 4) == b"FAIL" and "unknown host service" in _block(s)
    with _connect(fake_adb) as s:
        _send(s, "host:tport:serial:emulator-5556")
        assert _recv_exact(s, 4) == b"OKAY"
        assert struct.unpack("<Q", _recv_exact(s, 8))[0] == 2
        _send(s, "shell:getprop ro.serialno; echo X4EXIT:$?")
        assert _recv_exact(s, 4) == b"OKAY"
        out = b""
        while chunk := s.recv(4096):
            out += chunk
        assert out == b"emulator-5556\nX4EXIT:0\n"
    with _connect(fake_adb) as s:
        _send(s, "host:tport:serial:emulator-9999")
        assert _recv_exact(s, 4) == b"FAIL" and "not found" in _block(s)
    with _connect(fake_adb) as s:
        _send(s, "host-serial:emulator-5554:features")
        assert _recv_exact(s, 4) == b"OKAY" and "shell_v2" in _block(s)


def test_uiautomator_port_refuses_until_the_server_shell_runs(fake_adb):
    def tcp_9008() -> bytes:
        with _connect(fake_adb) as s:
            _send(s, "host:transport:emulator-5554")
            assert _recv_exact(s, 4) == b"OKAY"
            _send(s, "tcp:9008")
            return _recv_exact(s, 4)

    assert tcp_9008() == b"FAIL"
    launcher = _connect(fake_adb)
    _send(launcher, "host:transport:emulator-5554")
    assert _recv_exact(launcher, 4) == b"OKAY"
    _send(launcher, "shell:CLASSPATH=/data/local/tmp/u2.jar app_process / com.wetest.uia2.Main -p 9008")
    assert _recv_exact(launcher, 4) == b"OKAY"
    assert tcp_9008() == b"OKAY"
    launcher.close()  # the server dies with its shell
    deadline = time.monotonic() + 2
    while tcp_9008() == b"OKAY" and time.monotonic() < deadline:
        time.sleep(0.01)
    assert tcp_9008() == b"FAIL"


def test_adbutils_shell_sync_and_v2(fake_adb):
    import adbutils

    client = adbutils.AdbClient(port=fake_adb.port)
    client.wait_for(timeout=1)  # host:wait-for-any-device
    client.wait_for("emulator-5556", timeout=1)  # host-serial:…:wait-for-any-device
    assert [i.tags["transport_id"] for i in client.list(extended=True)] == ["1", "2"]
    dev = client.device("emulator-5554")
    assert dev.get_state() == "device" and dev.get_serialno() == "emulator-5554"
    assert dev.shell2("false").returncode == 1
    assert dev.shell2("nosuchcmd").returncode == 127
    assert dev.shell2("echo a && echo b || echo c").output == "a\nb\n"
    assert dev.shell2("getprop | grep boot_completed").output.strip() == "[sys.boot_completed]: [1]"
    v2 = dev.shell2("echo hi", v2=True)
    assert (v2.returncode, v2.stdout) == (0, "hi\n")
    assert dev.window_size() == (1080, 2400)
    dev.sync.push(b"payload", "/data/local/tmp/p.bin")
    assert dev.sync.read_bytes("/data/local/tmp/p.bin") == b"payload"
    assert dev.sync.stat("/data/local/tmp/p.bin").size == 7
    assert "p.bin" in [f.path for f in dev.sync.list("/data/local/tmp")]
    assert "<hierarchy" in dev.dump_hierarchy()  # uiautomator dump + sync pull
    assert Image.open(io.BytesIO(dev.shell(["screencap", "-p"], encoding=None))).size == (1080, 2400)
    dev.app_start(SETTINGS)
    assert dev.app_current().package == SETTINGS
    dev.keyevent("KEYCODE_HOME")
    assert dev.app_current().package == LAUNCHER


def test_json_rpc_stalls_no_request_on_delayed_acks(fake_adb):
    """A client that writes HTTP headers and body in two sends (http.client does) must not wait ~40 ms."""
    import adbutils

    dev = adbutils.AdbClient(port=fake_adb.port).device("emulator-5554")
    server_shell = dev.shell(
        "CLASSPATH=/data/local/tmp/u2.jar app_process / com.wetest.uia2.Main -p 9008", stream=True
    )
    body = b'{"jsonrpc": "2.0", "id": 1, "method": "deviceInfo", "params": []}'
    head = f"POST /jsonrpc/0 HTTP/1.1\r\nHost: x\r\nContent-Length: {len(body)}\r\n\r\n".encode()
    times = []
    for _ in range(7):
        sock = dev.create_connection(adbutils.Network.TCP, 9008)
        start = time.perf_counter()
        sock.send(head)
        sock.send(body)
        reply = sock.recv(65536)
        times.append(time.perf_counter() - start)
        sock.close()
        assert reply.startswith(b"HTTP/1.1 200") and b"displayWidth" in reply
    server_shell.close()
    assert statistics.median(times) < 0.025, times


def _use_unmodified_client(monkeypatch, port: int):
    """What a user gets with ANDROID_ADB_SERVER_PORT exported before starting Python."""
    import adbutils

    monkeypatch.setenv("ANDROID_ADB_SERVER_PORT", str(port))
    monkeypatch.setattr(adbutils, "adb", adbutils.AdbClient())
    import uiautomator2

    return uiautomator2


def _drive(u2, serial: str) -> None:
    d = u2.connect(serial)
    image = d.screenshot()
    assert image.size == (1080, 2400)
    assert "<hierarchy" in d.dump_hierarchy()
    d.app_start(SETTINGS)
    assert d.app_current()["package"] == SETTINGS
    d(text="About phone").click()
    d(text="Device name").click()
    field = d(className="android.widget.EditText")
    assert field.exists
    field.click()
    assert d(focused=True).exists
    d.send_keys(" XL")
    assert d(focused=True).get_text().endswith(" XL")
    d.press("back")  # the keyboard
    d.press("back")  # the dialog
    assert d(text="Device name").exists
    d.press("home")
    assert d.app_current()["package"] == LAUNCHER
    d.click(10, 10)  # integer pixels straight through
    with pytest.raises(u2.UiObjectNotFoundError):
        d(text="No such thing").get_text(timeout=0.1)


def test_unmodified_uiautomator2_changes_the_simulated_phone(fake_adb, monkeypatch):
    u2 = _use_unmodified_client(monkeypatch, fake_adb.port)
    _drive(u2, "emulator-5556")
    phone = fake_adb.devices["emulator-5556"].phone
    assert phone.foreground()[0] == LAUNCHER
    assert phone.s.clipboard == " XL"  # send_keys went through the clipboard path
    assert fake_adb.devices["emulator-5554"].phone.s.inputs == 0  # the other phone untouched


def test_sim_serve_as_a_process_serves_the_unmodified_client(monkeypatch, no_real_adb):
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "openmobile_cli.commands_sim_serve",
            "--adb-port",
            str(port),
            "--devices",
            "2",
        ],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        banner = proc.stdout.readline()  # printed once the socket is listening
        assert f"listening on 127.0.0.1:{port}" in banner, banner + proc.stdout.read()
        u2 = _use_unmodified_client(monkeypatch, port)
        import adbutils

        assert [d.serial for d in adbutils.adb.device_list()] == ["emulator-5554", "emulator-5556"]
        _drive(u2, "emulator-5554")
    finally:
        proc.terminate()
        proc.wait(10)
    assert proc.returncode == 0


def test_shell_lists_and_quoting():
    dev = SimAndroid("emulator-5554", Phone(seed=1))
    assert adb_shell.split_list("a 'b;c' && d || e; f | g") == [
        ("", "a 'b;c' "),
        ("&&", " d "),
        ("||", " e"),
        (";", " f "),
        ("|", " g"),
    ]
    assert adb_shell.run(dev, "echo 'a;b'; false; echo X4EXIT:$?") == (b"a;b\nX4EXIT:1\n", 0)
    assert adb_shell.run(dev, "screencap -p /sdcard/s.png && ls /sdcard")[0] == b"s.png\n"
    assert adb_shell.run(dev, "getprop ro.serialno > /data/local/tmp/sn; cat /data/local/tmp/sn")[0] == (
        b"emulator-5554\n"
    )
    assert (
        adb_shell.uiautomator_launch_port(
            "CLASSPATH=/data/local/tmp/u2.jar app_process / com.wetest.uia2.Main -p 9010"
        )
        == 9010
    )
    assert adb_shell.uiautomator_launch_port("echo hi") is None
