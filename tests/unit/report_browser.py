"""Headless Chromium over the DevTools protocol, for the report's browser test and its screenshots:
load a page from disk, collect console errors and failed loads, check every image, take a screenshot."""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser")) if p), None)


@dataclass
class PageCheck:
    url: str
    errors: list[str] = field(default_factory=list)
    images: list[tuple[str, bool]] = field(default_factory=list)
    text: str = ""


class Browser:
    """One headless Chromium process (started by this object, ended by ``close``)."""

    def __init__(self) -> None:
        if CHROMIUM is None:
            raise RuntimeError("chromium is not installed")
        self.profile = tempfile.mkdtemp(prefix="om-chromium-")
        self.proc = subprocess.Popen(
            [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--remote-debugging-port=0", f"--user-data-dir={self.profile}", "--window-size=1280,900",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        deadline = time.monotonic() + 60
        url = None
        while time.monotonic() < deadline and url is None:
            line = self.proc.stderr.readline() if self.proc.stderr else ""
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                url = m.group(1)
            elif not line and self.proc.poll() is not None:
                break
        if url is None:
            self.close()
            raise RuntimeError("chromium did not start its DevTools endpoint")
        from websockets.sync.client import connect

        self.ws = connect(url, max_size=None, open_timeout=30)
        self._id = 0
        self.events: list[dict] = []
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable", session=True)

    def call(self, method: str, session: bool = False, **params) -> dict:
        self._id += 1
        msg: dict = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv(timeout=60))
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def _wait_load(self, timeout: float = 60) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(e.get("method") == "Page.loadEventFired" for e in self.events):
                return
            try:
                self.events.append(json.loads(self.ws.recv(timeout=max(0.1, deadline - time.monotonic()))))
            except TimeoutError:
                break
        raise RuntimeError("the page did not finish loading")

    def check(self, page: Path, screenshot: Path | None = None, full_page: bool = False) -> PageCheck:
        self.events = []
        url = page.resolve().as_uri()
        self.call("Page.navigate", session=True, url=url)
        self._wait_load()
        result = PageCheck(url)
        for e in self.events:
            p = e.get("params", {})
            if e.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                result.errors.append(json.dumps(p.get("args", []))[:300])
            elif e.get("method") == "Runtime.exceptionThrown":
                result.errors.append(json.dumps(p.get("exceptionDetails", {}))[:300])
            elif e.get("method") == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                result.errors.append(p["entry"].get("text", "") + " " + p["entry"].get("url", ""))
        js = "JSON.stringify(Array.from(document.images).map(i => [i.getAttribute('src'), i.complete && i.naturalWidth > 0]))"
        value = self.call("Runtime.evaluate", session=True, expression=js, returnByValue=True)["result"][
            "value"
        ]
        result.images = [tuple(x) for x in json.loads(value)]
        text = self.call(
            "Runtime.evaluate", session=True, expression="document.body.innerText", returnByValue=True
        )
        result.text = text["result"]["value"]
        if screenshot is not None:
            params: dict = {"format": "png"}
            if full_page:
                metrics = self.call("Page.getLayoutMetrics", session=True)["cssContentSize"]
                params["clip"] = {
                    "x": 0,
                    "y": 0,
                    "width": 1280,
                    "height": min(metrics["height"], 2400),
                    "scale": 1,
                }
                params["captureBeyondViewport"] = True
            data = self.call("Page.captureScreenshot", session=True, **params)["data"]
            screenshot.write_bytes(base64.b64decode(data))
        return result

    def close(self) -> None:
        try:
            if getattr(self, "ws", None) is not None:
                self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
            shutil.rmtree(self.profile, ignore_errors=True)
