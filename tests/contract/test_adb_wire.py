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


def _sync(server, serial: str = "emulator-5554") -> socket.socket:
    s = _connect(server)
    _send(s, f"host:transport:{serial}")
    assert _recv_exact(s, 4) == b"OKAY"
    _send(s, "sync:")
    assert _recv_exact(s, 4) == b"OKAY"
    return s


def _request(s: socket.socket, cmd: bytes, path: str, extra: bytes = b"") -> None:
    s.sendall(cmd + struct.pack("<I", len(path)) + path.encode() + extra)


def test_sync_v2_requests_by_hand(fake_adb):
    """What the features promise (stat_v2, ls_v2, sendrecv_v2): the records of file_sync_protocol.h."""
    stat_v2 = struct.Struct("<4sIQQIIIIQqqq")
    dent_v2 = struct.Struct("<4sIQQIIIIQqqqI")
    with _sync(fake_adb) as s:
        _request(s, b"SND2", "/sdcard/v2/a.txt", b"SND2" + struct.pack("<II", 0o100600, 0))
        s.sendall(b"DATA" + struct.pack("<I", 5) + b"hello" + b"DONE" + struct.pack("<I", 1_600_000_000))
        assert _recv_exact(s, 8) == b"OKAY\0\0\0\0"
        _request(s, b"STA2", "/sdcard/v2/a.txt")
        tag, error, _dev, ino, mode, nlink, _uid, _gid, size, _atime, mtime, _ctime = stat_v2.unpack(
            _recv_exact(s, stat_v2.size)
        )
        assert (tag, error, mode, nlink, size, mtime) == (b"STA2", 0, 0o100600, 1, 5, 1_600_000_000) and ino
        _request(s, b"LST2", "/sdcard/v2/missing")
        assert stat_v2.unpack(_recv_exact(s, stat_v2.size))[:2] == (b"LST2", 2)  # ENOENT
        _request(s, b"LIS2", "/sdcard/v2")
        entry = dent_v2.unpack(_recv_exact(s, dent_v2.size))
        assert (entry[0], entry[4], entry[8]) == (b"DNT2", 0o100600, 5)
        assert _recv_exact(s, entry[-1]) == b"a.txt"
        assert _recv_exact(s, dent_v2.size) == b"DONE" + bytes(dent_v2.size - 4)
        _request(s, b"RCV2", "/sdcard/v2/a.txt", b"RCV2" + struct.pack("<I", 0))
        assert _recv_exact(s, 21) == b"DATA" + struct.pack("<I", 5) + b"hello" + b"DONE\0\0\0\0"
        # a dry run answers OKAY and writes nothing
        _request(s, b"SND2", "/sdcard/v2/dry.txt", b"SND2" + struct.pack("<II", 0o100644, 0x8000_0000))
        s.sendall(b"DATA" + struct.pack("<I", 1) + b"x" + b"DONE" + struct.pack("<I", 0))
        assert _recv_exact(s, 8) == b"OKAY\0\0\0\0"
        _request(s, b"STA2", "/sdcard/v2/dry.txt")
        assert stat_v2.unpack(_recv_exact(s, stat_v2.size))[1] == 2
        # compression is not advertised, so it is refused
        _request(s, b"RCV2", "/sdcard/v2/a.txt", b"RCV2" + struct.pack("<I", 1))
        assert _recv_exact(s, 4) == b"FAIL" and b"unknown flags" in _recv_exact(s, 4 + 16)[4:]
    assert fake_adb.devices["emulator-5554"].read("/sdcard/v2/a.txt") == b"hello"
    with _connect(fake_adb) as s:
        _send(s, "host-serial:emulator-5554:features")
        assert _recv_exact(s, 4) == b"OKAY"
        features = set(_block(s).split(","))
    assert {"stat_v2", "ls_v2", "sendrecv_v2"} <= features
    assert not features & {"sendrecv_v2_brotli", "sendrecv_v2_lz4", "sendrecv_v2_zstd", "abb_exec", "cmd"}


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
    assert adb_shell.run(dev, "grep 5554 < /data/local/tmp/sn") == (b"emulator-5554\n", 0)
    assert adb_shell.run(dev, "cat < /data/local/tmp/nope")[1] == 1
    assert adb_shell.run(dev, "rm -f /data/local/tmp/sn </dev/null && cat /data/local/tmp/sn")[1] == 1
    assert (
        adb_shell.uiautomator_launch_port(
            "CLASSPATH=/data/local/tmp/u2.jar app_process / com.wetest.uia2.Main -p 9010"
        )
        == 9010
    )
    assert adb_shell.uiautomator_launch_port("echo hi") is None
