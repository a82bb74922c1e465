"""The on-device uiautomator server of a simulated phone: HTTP on ``tcp:9008`` and its JSON-RPC methods.

uiautomator2 talks HTTP through the adb ``tcp:9008`` service: ``GET /ping`` → ``pong`` and
``POST /jsonrpc/0`` with ``{"jsonrpc": "2.0", "id": …, "method": M, "params": […]}`` answered by
``{"result": …}`` or ``{"error": {"code", "message", "data"}}``. Selectors are matched by
``ui_selector`` against the phone's own accessibility dump.
"""

from __future__ import annotations

import base64
import io
import json
import time
from collections.abc import Callable
from typing import Any, Protocol

from PIL import Image

from openmobile_core.sim.adb.android import SimAndroid
from openmobile_core.sim.adb.ui_selector import find, find_all
from openmobile_core.ui.element import UIElement

NOT_FOUND = "androidx.test.uiautomator.UiObjectNotFoundException"
KEYCODES = {3: "home", 4: "back", 66: "enter", 82: "menu"}
KEYS = {"home": "home", "back": "back", "enter": "enter", "menu": "menu"}
MAX_BODY = 8 << 20
LONG_PRESS_MS = 400  # ViewConfiguration's default long-press timeout: a longer press is a long click


class Stream(Protocol):
    def read_until(self, marker: bytes, limit: int = 65536) -> bytes | None: ...

    def read_exact(self, n: int) -> bytes | None: ...

    def send(self, data: bytes) -> None: ...


class RpcError(Exception):
    def __init__(self, code: int, message: str, data: str = "") -> None:
        super().__init__(message)
        self.code, self.message, self.data = code, message, data


# HTTP ------------------------------------------------------------------------------------------------
def serve_http(stream: Stream, dev: SimAndroid) -> None:
    """Answer HTTP requests on one adb ``tcp:`` stream until the client closes it."""
    while True:
        head = stream.read_until(b"\r\n\r\n")
        if not head:
            return
        lines = head.decode("latin-1").split("\r\n")
        try:
            method, path, _ = lines[0].split(" ", 2)
        except ValueError:
            stream.send(_response(400, b"bad request", "text/plain"))
            return
        headers = {k.strip().lower(): v.strip() for k, _, v in (ln.partition(":") for ln in lines[1:] if ln)}
        length = int(headers.get("content-length", "0") or 0)
        if length > MAX_BODY:
            stream.send(_response(413, b"too large", "text/plain"))
            return
        body = stream.read_exact(length) if length else b""
        if body is None:
            return
        status, payload, ctype = handle_http(dev, method, path, body)
        stream.send(_response(status, payload, ctype))
        if headers.get("connection", "").lower() == "close":
            return


def _response(status: int, body: bytes, ctype: str) -> bytes:
    reason = {200: "OK", 400: "Bad Request", 404: "Not Found", 413: "Payload Too Large"}.get(status, "Error")
    head = (
        f"HTTP/1.1 {status} {reason}\r\nContent-Type: {ctype}\r\nContent-Length: {len(body)}\r\n"
        "Connection: keep-alive\r\n\r\n"
    )
    return head.encode() + body  # one write: headers and body leave in the same segment


def handle_http(dev: SimAndroid, method: str, path: str, body: bytes) -> tuple[int, bytes, str]:
    path = path.split("?", 1)[0]
    if method == "GET" and path == "/ping":
        return 200, b"pong", "text/plain"
    if method == "GET" and path in ("/info", "/version"):
        info = device_info(dev) if path == "/info" else "2.4.0"
        return 200, json.dumps(info).encode(), "application/json"
    if method == "POST" and path.startswith("/jsonrpc/"):
        try:
            request = json.loads(body or b"{}")
        except ValueError:
            return 200, json.dumps(_error(None, -32700, "Parse error")).encode(), "application/json"
        return 200, json.dumps(handle_jsonrpc(dev, request)).encode(), "application/json"
    return 404, b"not found", "text/plain"


# JSON-RPC --------------------------------------------------------------------------------------------
def _error(rid: Any, code: int, message: str, data: str = "") -> dict[str, Any]:
    return {"jsonrpc": "2.0", "id": rid, "error": {"code": code, "message": message, "data": data}}


def handle_jsonrpc(dev: SimAndroid, request: Any) -> dict[str, Any]:
    if not isinstance(request, dict) or not isinstance(request.get("method"), str):
        return _error(None, -32600, "Invalid Request")
    rid, name = request.get("id"), request["method"]
    params = request.get("params") or []
    if isinstance(params, dict):
        params = list(params.values())
    method = METHODS.get(name)
    if method is None:
        return _error(rid, -32601, f"Method not found: {name}")
    try:
        result = method(dev, *params)
    except RpcError as exc:
        return _error(rid, exc.code, exc.message, exc.data)
    except (TypeError, ValueError, KeyError, IndexError) as exc:
        return _error(rid, -32602, f"java.lang.IllegalArgumentException: {exc}")
    return {"jsonrpc": "2.0", "id": rid, "result": result}


def device_info(dev: SimAndroid) -> dict[str, Any]:
    with dev.lock:
        package, _ = dev.foreground()
    w, h = dev.size
    return {
        "currentPackageName": package,
        "displayHeight": h,
        "displayWidth": w,
        "displayRotation": 0,
        "displaySizeDpX": round(w / 2.625),
        "displaySizeDpY": round(h / 2.625),
        "productName": dev.props["ro.product.name"],
        "screenOn": True,
        "sdkInt": int(dev.props["ro.build.version.sdk"]),
        "naturalOrientation": True,
    }


def _px(value: Any) -> int:
    return round(float(value))


def _dump(dev: SimAndroid, compressed: bool = False, max_depth: int = 50, *_: Any) -> str:
    with dev.lock:
        return dev.phone.hierarchy()


def _screenshot(dev: SimAndroid, scale: float = 1.0, quality: int = 80) -> str:
    with dev.lock:
        png = dev.phone.screenshot()
    image = Image.open(io.BytesIO(png)).convert("RGB")
    if scale and float(scale) != 1.0:
        image = image.resize((max(1, int(image.width * scale)), max(1, int(image.height * scale))))
    buf = io.BytesIO()
    image.save(buf, "JPEG", quality=int(quality))
    return base64.b64encode(buf.getvalue()).decode()


def _click(dev: SimAndroid, *args: Any) -> bool:
    if args and isinstance(args[0], dict):  # click(selector)
        element = _must_find(dev, args[0])
        with dev.lock:
            dev.phone.tap(*element.bounds.center)
        return True
    x, y = _px(args[0]), _px(args[1])
    long = len(args) > 2 and args[2] is not None and float(args[2]) >= LONG_PRESS_MS
    with dev.lock:
        (dev.phone.long_press if long else dev.phone.tap)(x, y)
    return True


def _long_click(dev: SimAndroid, *args: Any) -> bool:
    if args and isinstance(args[0], dict):
        element = _must_find(dev, args[0])
        x, y = element.bounds.center
    else:
        x, y = _px(args[0]), _px(args[1])
    with dev.lock:
        dev.phone.long_press(x, y)
    return True


def _swipe(dev: SimAndroid, fx: Any, fy: Any, tx: Any, ty: Any, steps: int = 55) -> bool:
    with dev.lock:
        dev.phone.swipe(_px(fx), _px(fy), _px(tx), _px(ty))
    return True


def _swipe_points(dev: SimAndroid, points: list[int], steps: int = 55) -> bool:
    if len(points) >= 4:
        _swipe(dev, points[0], points[1], points[-2], points[-1])
    return True


def _press_key(dev: SimAndroid, key: str) -> bool:
    name = KEYS.get(str(key).lower())
    if name is None:
        return False
    with dev.lock:
        dev.phone.press_key(name)
    return True


def _press_keycode(dev: SimAndroid, code: int, meta: int = 0) -> bool:
    name = KEYCODES.get(int(code))
    if name is None:
        return False
    with dev.lock:
        dev.phone.press_key(name)
    return True


def _inject(dev: SimAndroid, action: int, x: Any, y: Any, meta: int = 0) -> bool:
    """Raw touch events (``d.touch.down/up``): a down and an up make a tap or a swipe."""
    if action == 0:
        dev.touch_down = (_px(x), _px(y))
    elif action == 1:
        x0, y0 = dev.touch_down or (_px(x), _px(y))
        dev.touch_down = None
        with dev.lock:
            if abs(x0 - _px(x)) < 10 and abs(y0 - _px(y)) < 10:
                dev.phone.tap(x0, y0)
            else:
                dev.phone.swipe(x0, y0, _px(x), _px(y))
    return True


def _set_clipboard(dev: SimAndroid, label: Any, text: Any = None) -> None:
    with dev.lock:
        dev.phone.set_clipboard("" if text is None else str(text))


def _get_clipboard(dev: SimAndroid) -> str:
    with dev.lock:
        return dev.phone.clipboard()


def _paste(dev: SimAndroid) -> None:
    with dev.lock:
        if dev.phone.clipboard():
            dev.phone.type_text(dev.phone.clipboard())


def _clear_input(dev: SimAndroid) -> None:
    with dev.lock:
        dev.phone.clear_text()


# selectors -------------------------------------------------------------------------------------------
def _must_find(dev: SimAndroid, selector: dict[str, Any]) -> UIElement:
    element = find(dev, selector)
    if element is None:
        raise RpcError(-32002, f"{NOT_FOUND}: UiSelector{_describe(selector)}", NOT_FOUND)
    return element


def _describe(selector: dict[str, Any]) -> str:
    return "[" + ", ".join(f"{k}={v}" for k, v in selector.items() if k not in ("mask",) and v != []) + "]"


def _info(element: UIElement) -> dict[str, Any]:
    b = element.bounds
    bounds = {"left": b.left, "top": b.top, "right": b.right, "bottom": b.bottom}
    return {
        "bounds": bounds,
        "visibleBounds": dict(bounds),
        "childCount": 0,
        "className": element.class_name,
        "contentDescription": element.content_desc or None,
        "packageName": element.package,
        "resourceName": element.resource_id or None,
        "text": element.text,
        "checkable": element.checkable,
        "checked": element.checked,
        "clickable": element.clickable,
        "enabled": element.enabled,
        "focusable": element.focusable,
        "focused": element.focused,
        "longClickable": element.long_clickable,
        "scrollable": element.scrollable,
        "selected": element.selected,
    }


def _wait(dev: SimAndroid, selector: dict[str, Any], timeout_ms: int, gone: bool) -> bool:
    deadline = time.monotonic() + max(0, int(timeout_ms)) / 1000
    while True:
        if (find(dev, selector) is None) is gone:
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.05)  # poll interval while another client drives the screen


def _focus(dev: SimAndroid, selector: dict[str, Any]) -> UIElement:
    element = _must_find(dev, selector)
    with dev.lock:
        if not element.focused:
            dev.phone.tap(*element.bounds.center)
    return element


def _set_text(dev: SimAndroid, selector: dict[str, Any], text: Any) -> bool:
    _focus(dev, selector)
    with dev.lock:
        dev.phone.clear_text()
        if text:
            dev.phone.type_text(str(text))
    return True


def _clear_field(dev: SimAndroid, selector: dict[str, Any]) -> None:
    _focus(dev, selector)
    with dev.lock:
        dev.phone.clear_text()


def _noop(dev: SimAndroid, *args: Any) -> None:
    return None


METHODS: dict[str, Callable[..., Any]] = {
    "dumpWindowHierarchy": _dump,
    "takeScreenshot": _screenshot,
    "deviceInfo": device_info,
    "click": _click,
    "longClick": _long_click,
    "swipe": _swipe,
    "swipePoints": _swipe_points,
    "drag": lambda dev, sx, sy, ex, ey, steps=100: _swipe(dev, sx, sy, ex, ey),
    "pressKey": _press_key,
    "pressKeyCode": _press_keycode,
    "injectInputEvent": _inject,
    "setClipboard": _set_clipboard,
    "getClipboard": _get_clipboard,
    "pasteClipboard": _paste,
    "clearInputText": _clear_input,
    "exist": lambda dev, sel: find(dev, sel) is not None,
    "count": lambda dev, sel: len(find_all(dev, {k: v for k, v in sel.items() if k != "instance"})),
    "objInfo": lambda dev, sel: _info(_must_find(dev, sel)),
    "objInfoOfAllInstances": lambda dev, sel: [_info(e) for e in find_all(dev, sel)],
    "waitForExists": lambda dev, sel, ms=0: _wait(dev, sel, ms, gone=False),
    "waitUntilGone": lambda dev, sel, ms=0: _wait(dev, sel, ms, gone=True),
    "getText": lambda dev, sel: _must_find(dev, sel).text,
    "setText": _set_text,
    "clearTextField": _clear_field,
    "getLastToast": _noop,
    "clearLastToast": _noop,
    "getLastTraversedText": _noop,
    "clearLastTraversedText": _noop,
    "wakeUp": _noop,
    "sleep": _noop,
    "freezeRotation": _noop,
    "setOrientation": _noop,
    "openNotification": lambda dev: False,
    "openQuickSettings": lambda dev: False,
}
