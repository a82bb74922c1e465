"""A fake adb server on 127.0.0.1 fronting simulated phones, speaking the real adb host protocol.

With ``ANDROID_ADB_SERVER_PORT`` pointing at it, the unmodified adbutils and uiautomator2 clients
see N emulators (``emulator-5554``, ``emulator-5556``, …). Wire format: a request is 4 hex digits of
length + payload; a reply is ``OKAY`` or ``FAIL`` + 4-hex length + message. ``host:tport:serial:S``
answers ``OKAY`` + an 8-byte little-endian transport id and the same socket then carries one device
service: ``shell:``/``shell,v2:``/``exec:`` (``shell``), ``sync:`` (``sync``) or ``tcp:9008``
(HTTP to the uiautomator server of ``uiautomator_rpc``).

One thread per connection, TCP_NODELAY on every socket and each reply in one write, so that no
request waits on Nagle and delayed ACKs. ``start()`` returns once the socket is listening: a
client that found no server would silently start a real adb instead.
"""

from __future__ import annotations

import socket
import struct
import threading
from collections.abc import Iterable

from openmobile_core.sim.adb import shell
from openmobile_core.sim.adb.android import SimAndroid
from openmobile_core.sim.adb.sync import serve_sync
from openmobile_core.sim.adb.uiautomator_rpc import serve_http
from openmobile_core.sim.phone import Phone
from openmobile_core.sim.seeds import derive_seed

ADB_VERSION = 41
# Only what the simulated device implements: a client picks its protocol from this list (an adb
# that sees stat_v2 sends STA2 and aborts on any other answer). No compression, abb, cmd or apex.
FEATURES = "shell_v2,stat_v2,ls_v2,fixed_push_mkdir,sendrecv_v2,sendrecv_v2_dry_run_send"
_QUICKACK = getattr(socket, "TCP_QUICKACK", None)  # Linux only


def emulator_serial(index: int, base_port: int = 5554) -> str:
    return f"emulator-{base_port + 2 * index}"


def sim_androids(count: int, seed: int = 0) -> list[SimAndroid]:
    """``count`` simulated emulators with serials ``emulator-5554``, … and seeds derived from ``seed``."""
    return [
        SimAndroid(emulator_serial(i), Phone(seed=derive_seed(seed, i)), transport_id=i + 1)
        for i in range(count)
    ]


class _Conn:
    """A client socket with a read buffer (the adb framing, then HTTP, share one byte stream)."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.buf = bytearray()

    def _fill(self) -> bool:
        try:
            chunk = self.sock.recv(65536)
            if _QUICKACK is not None:
                # Acknowledge at once: a client that writes HTTP headers and body in two sends
                # (http.client does) holds the body under Nagle until this ACK; a delayed ACK
                # would stall every JSON-RPC call by ~40 ms.
                self.sock.setsockopt(socket.IPPROTO_TCP, _QUICKACK, 1)
        except OSError:
            return False
        if not chunk:
            return False
        self.buf += chunk
        return True

    def read_exact(self, n: int) -> bytes | None:
        while len(self.buf) < n:
            if not self._fill():
                return None
        data = bytes(self.buf[:n])
        del self.buf[:n]
        return data

    def read_until(self, marker: bytes, limit: int = 65536) -> bytes | None:
        while True:
            at = self.buf.find(marker)
            if at >= 0:
                data = bytes(self.buf[: at + len(marker)])
                del self.buf[: at + len(marker)]
                return data
            if len(self.buf) > limit or not self._fill():
                return None

    def send(self, data: bytes) -> None:
        self.sock.sendall(data)

    def okay(self, data: bytes = b"") -> None:
        self.send(b"OKAY" + data)

    def fail(self, message: str) -> None:
        raw = message.encode()
        self.send(b"FAIL" + f"{len(raw):04x}".encode() + raw)

    def block(self, text: str) -> bytes:
        raw = text.encode()
        return f"{len(raw):04x}".encode() + raw


class FakeAdbServer:
    """An adb server on ``host:port`` (port 0 picks a free one) for the given simulated devices."""

    def __init__(self, devices: Iterable[SimAndroid], host: str = "127.0.0.1", port: int = 0) -> None:
        self.devices = {d.serial: d for d in devices}
        self.host = host
        self._requested_port = port
        self.port = port
        self._listener: socket.socket | None = None
        self._clients: set[socket.socket] = set()
        self._guard = threading.Lock()
        self._stopped = threading.Event()
        self._gate = threading.Event()
        self._gate.set()

    # lifecycle -----------------------------------------------------------------------------------------
    def start(self) -> FakeAdbServer:
        listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        listener.bind((self.host, self._requested_port))
        listener.listen(128)
        self.port = listener.getsockname()[1]
        self._listener = listener
        threading.Thread(target=self._accept_loop, name=f"adb-server:{self.port}", daemon=True).start()
        return self

    def stop(self) -> None:
        """Stop listening and drop every open connection (what killing the adb server does)."""
        self._stopped.set()
        self._gate.set()
        if self._listener is not None:
            try:
                self._listener.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            self._listener.close()
        with self._guard:
            clients = list(self._clients)
        for sock in clients:
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def freeze(self) -> None:
        """Keep accepting connections but answer nothing (a hung adb server), until ``thaw``."""
        self._gate.clear()

    def thaw(self) -> None:
        self._gate.set()

    def wait(self, timeout: float | None = None) -> bool:
        return self._stopped.wait(timeout)

    @property
    def stopped(self) -> bool:
        return self._stopped.is_set()

    def __enter__(self) -> FakeAdbServer:
        return self.start() if self._listener is None else self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _accept_loop(self) -> None:
        assert self._listener is not None
        while not self._stopped.is_set():
            try:
                sock, _ = self._listener.accept()
            except OSError:
                return
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            with self._guard:
                self._clients.add(sock)
            threading.Thread(target=self._serve, args=(sock,), daemon=True).start()

    def _serve(self, sock: socket.socket) -> None:
        conn = _Conn(sock)
        try:
            self._session(conn)
        except OSError:
            pass
        finally:
            with self._guard:
                self._clients.discard(sock)
            try:
                sock.close()
            except OSError:
                pass

    # protocol ------------------------------------------------------------------------------------------
    def _request(self, conn: _Conn) -> str | None:
        while not self._gate.wait(0.05):
            if self._stopped.is_set():
                return None
        head = conn.read_exact(4)
        if head is None:
            return None
        try:
            size = int(head, 16)
        except ValueError:
            return None
        payload = conn.read_exact(size)
        return None if payload is None else payload.decode("utf-8", errors="replace")

    def _session(self, conn: _Conn) -> None:
        request = self._request(conn)
        if request is None:
            return
        device = self._host(conn, request)
        if device is None:
            return
        service = self._request(conn)
        if service is not None:
            self._device_service(conn, device, service)

    def _find(self, serial: str | None) -> SimAndroid | None:
        if serial is None:
            return next(iter(self.devices.values()), None)
        return self.devices.get(serial)

    def _by_id(self, value: str) -> SimAndroid | None:
        return next((d for d in self.devices.values() if str(d.transport_id) == value), None)

    def _host(self, conn: _Conn, request: str) -> SimAndroid | None:
        """Answer a host service; return the device when the socket switched to its transport."""
        if request.startswith("host-serial:"):
            rest = request[len("host-serial:") :]
            serial = next((s for s in self.devices if rest.startswith(s + ":")), rest.rsplit(":", 1)[0])
            return self._targeted(conn, self._find(serial), serial, rest[len(serial) + 1 :])
        if request.startswith("host-transport-id:"):
            tid, _, command = request[len("host-transport-id:") :].partition(":")
            return self._targeted(conn, self._by_id(tid), f"transport {tid}", command)
        if request.startswith(("host-local:", "host-usb:")):
            return self._targeted(conn, self._find(None), "any", request.split(":", 1)[1])
        name = request[len("host:") :] if request.startswith("host:") else request
        if name == "version":
            conn.okay(conn.block(f"{ADB_VERSION:04x}"))
        elif name in ("features", "get-state", "get-serialno"):  # of the only (here: first) device
            return self._targeted(conn, self._find(None), "any", name)
        elif name == "host-features":  # the server's own; the adb binary intersects both lists
            conn.okay(conn.block(FEATURES))
        elif name in ("devices", "devices-l", "track-devices"):
            conn.okay(conn.block(self._device_list(long=name == "devices-l")))
            if name == "track-devices":  # the list never changes: hold the stream until it closes
                while conn.read_exact(1) is not None:
                    pass
        elif name == "kill":
            conn.okay()
            threading.Thread(target=self.stop, daemon=True).start()
        elif name.startswith(("tport:", "transport")):
            return self._switch(conn, name)
        elif name.startswith(("connect:", "disconnect:")):
            target = name.split(":", 1)[1]
            conn.okay(conn.block(f"failed to connect to '{target}': simulated adb server"))
        elif name == "list-forward":
            conn.okay(conn.block(""))
        elif name.startswith("wait-for-"):
            return self._targeted(conn, self._find(None), "any", name)
        else:
            conn.fail(f"unknown host service '{name}'")
        return None

    def _switch(self, conn: _Conn, name: str) -> SimAndroid | None:
        if name.startswith("tport:"):
            kind = name[len("tport:") :]
            serial = kind[len("serial:") :] if kind.startswith("serial:") else None
            device = self._find(serial)
            if device is None:
                conn.fail(f"device '{serial}' not found" if serial else "no devices/emulators found")
                return None
            conn.okay(struct.pack("<Q", device.transport_id))
            return device
        if name.startswith("transport-id:"):
            device = self._by_id(name[len("transport-id:") :])
        elif name.startswith("transport:"):
            device = self._find(name[len("transport:") :])
        else:  # transport-any / -local / -usb
            device = self._find(None)
        if device is None:
            conn.fail(f"device '{name.split(':', 1)[-1]}' not found")
            return None
        conn.okay()
        return device

    def _targeted(self, conn: _Conn, device: SimAndroid | None, who: str, command: str) -> SimAndroid | None:
        if device is None:
            conn.fail(f"device '{who}' not found")
            return None
        if command == "features":
            conn.okay(conn.block(FEATURES))
        elif command == "get-state":
            conn.okay(conn.block("device"))
        elif command == "get-serialno":
            conn.okay(conn.block(device.serial))
        elif command == "get-devpath":
            conn.okay(conn.block("unknown"))
        elif command.startswith("wait-for-"):
            conn.send(b"OKAYOKAY")
        elif command == "list-forward":
            conn.okay(conn.block(""))
        elif command.startswith("killforward"):
            conn.send(b"OKAYOKAY")
        else:
            conn.fail(f"'{command}' is not supported by the simulated adb server")
        return None

    def _device_list(self, long: bool) -> str:
        lines = []
        for d in self.devices.values():
            if long:
                lines.append(
                    f"{d.serial:<22} device product:{d.props['ro.product.name']} "
                    f"model:{d.props['ro.product.model']} device:{d.props['ro.product.device']} "
                    f"transport_id:{d.transport_id}"
                )
            else:
                lines.append(f"{d.serial}\tdevice")
        return "".join(line + "\n" for line in lines)

    # device services -------------------------------------------------------------------------------------
    def _device_service(self, conn: _Conn, device: SimAndroid, service: str) -> None:
        name, _, arg = service.partition(":")
        kind, *options = name.split(",")
        if kind in ("shell", "exec"):
            self._shell(conn, device, arg, v2="v2" in options and kind == "shell")
        elif kind == "sync":
            conn.okay()
            serve_sync(conn, device)
        elif kind == "tcp" and arg.isdigit():
            if not device.uiautomator_running or int(arg) != device.uiautomator_port:
                conn.fail("connect failed: Connection refused")
                return
            conn.okay()
            serve_http(conn, device)
        elif kind == "host":  # a host request on a device transport (adb forward sends these)
            conn.fail(f"'{arg.split(':', 1)[0]}' is not supported by the simulated adb server")
        elif kind in ("root", "unroot"):
            conn.okay(b"adbd is already running as root\n")
        else:
            conn.fail(f"unknown device service '{name}'")

    def _shell(self, conn: _Conn, device: SimAndroid, command: str, v2: bool) -> None:
        if not command.strip():
            conn.fail("interactive shells are not supported by the simulated adb server")
            return
        port = shell.uiautomator_launch_port(command)
        if port is not None:
            self._uiautomator(conn, device, port, v2)
            return
        output, status = shell.run(device, command)
        if v2:
            conn.okay(_packet(1, output) + _packet(3, bytes([status & 0xFF])))
        else:
            conn.okay(output)

    def _uiautomator(self, conn: _Conn, device: SimAndroid, port: int, v2: bool) -> None:
        """The ``app_process … com.wetest.uia2.Main`` shell: the server lives while the stream is open."""
        device.uiautomator_port = port
        device.uiautomator_started()
        try:
            banner = b"[server] INFO: [UiAutomator2Server] Starting Server\n"
            conn.okay(_packet(1, banner) if v2 else banner)
            while conn.read_exact(1) is not None:
                pass
        finally:
            device.uiautomator_stopped()


def _packet(kind: int, data: bytes) -> bytes:
    """A shell protocol v2 packet: id byte, little-endian length, payload."""
    return bytes([kind]) + struct.pack("<I", len(data)) + data


def serve(devices: Iterable[SimAndroid], host: str = "127.0.0.1", port: int = 5037) -> FakeAdbServer:
    """Start a server (listening when this returns); ``wait()`` on it to serve until it is stopped."""
    return FakeAdbServer(devices, host=host, port=port).start()
