#!/usr/bin/env python
"""Screenshots of the real Prefect UI for one pipeline run (docs/operations.md): the pipeline flow
run, a stage's task runs, its artifacts, the table and markdown artifacts, the logs, the runs
filtered by the run's tag and the deployments, taken with the distribution's headless Chromium
over the DevTools protocol, each only once the page shows what it is meant to show.

    python deploy/ui_screenshots.py --api http://127.0.0.1:4200/api --run nightly --out DIR

Writes ``DIR/<nn>-<page>.png`` and ``DIR/pages.json`` (per page: its URL, file and the text it
showed). The server must serve its UI with ``PREFECT_UI_API_URL`` set to its API URL.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import quote

import httpx
from prefect.client.base import PrefectHttpxSyncClient

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")
# Markers of a page still loading in Prefect's UI (skeleton placeholders and spinners).
LOADING_JS = "document.querySelectorAll('.animate-pulse, .animate-spin, [aria-busy=\"true\"]').length"


class ScreenshotError(RuntimeError):
    """Chromium missing, the server unreachable, the run unknown, or a page that never loaded."""


@dataclass(frozen=True)
class Page:
    name: str  # file stem, e.g. "01-pipeline-run"
    path: str  # UI route below the UI's base, with its query string
    expect: tuple[str, ...]  # texts the page must show before it is taken
    title: str  # what the page shows, for the manifest and docs
    height: int = 0  # 0: the viewport's height; otherwise the page is taken this tall (clipped)
    width: int = 0  # at least this wide (px): a wide table would otherwise scroll and hide columns


@dataclass
class Shot:
    name: str
    title: str
    url: str
    file: str
    expect: list[str]
    seconds: float  # how long the page took to load and settle
    text: str = field(repr=False, default="")


# ---------------------------------------------------------------- the server: what to show


def api_url(arg: str | None) -> str:
    url = arg or os.environ.get("PREFECT_API_URL")
    if not url:
        raise ScreenshotError("no Prefect API URL: pass --api http://HOST:PORT/api or set PREFECT_API_URL")
    return url.rstrip("/")


def check_server(client: httpx.Client, api: str) -> None:
    try:
        health = client.get("/health", timeout=10)
    except httpx.HTTPError as exc:
        raise ScreenshotError(
            f"Prefect server at {api} is unreachable ({type(exc).__name__}: {exc})"
        ) from None
    if health.status_code != 200:
        raise ScreenshotError(f"Prefect server at {api} answered /health with HTTP {health.status_code}")


def ui_base(client: httpx.Client, api: str) -> str:
    """The UI's root URL: the API URL without ``/api`` plus the base of the V2 UI (``/v2`` while
    Prefect 3.9 serves both; the V1 UI goes away in 3.10)."""
    root = re.sub(r"/api$", "", api)
    try:
        settings = httpx.get(f"{root}/ui-settings", timeout=10).json()
    except (httpx.HTTPError, ValueError):
        raise ScreenshotError(
            f"no Prefect UI at {root} (is the server started with the UI enabled?)"
        ) from None
    if settings.get("api_url", "").rstrip("/") != api:
        raise ScreenshotError(
            f"the UI at {root} talks to {settings.get('api_url')!r}, not {api}: start the server with "
            f"PREFECT_UI_API_URL={api}"
        )
    base = settings.get("v2_base_url") or "/"
    return root + ("" if base == "/" else base.rstrip("/"))


def _post(client: httpx.Client, path: str, body: dict[str, Any]) -> Any:
    reply = client.post(path, json=body)
    reply.raise_for_status()
    return reply.json()


def pipeline_run(client: httpx.Client, run: str | None) -> dict[str, Any]:
    """The latest ``pipeline`` flow run, of ``run`` when given (named ``<run>-pipeline``)."""
    body: dict[str, Any] = {"flows": {"name": {"any_": ["pipeline"]}}, "sort": "START_TIME_DESC", "limit": 1}
    if run:
        body["flow_runs"] = {"name": {"any_": [f"{run}-pipeline"]}}
    found = _post(client, "/flow_runs/filter", body)
    if not found:
        raise ScreenshotError(
            f"no pipeline flow run {run + '-pipeline' if run else ''} on this server".replace("  ", " ")
        )
    return found[0]


def run_id_of(flow_run: dict[str, Any]) -> str:
    params = (flow_run.get("parameters") or {}).get("params") or {}
    return str(params.get("run") or flow_run["name"].removesuffix("-pipeline"))


def subflow(client: httpx.Client, parent_id: str, stage: str) -> dict[str, Any]:
    found = _post(
        client,
        "/flow_runs/filter",
        {
            "flow_runs": {"parent_flow_run_id": {"any_": [parent_id]}},
            "flows": {"name": {"any_": [stage]}},
            "sort": "START_TIME_DESC",
            "limit": 1,
        },
    )
    if not found:
        raise ScreenshotError(f"the pipeline flow run {parent_id} has no {stage} subflow run")
    return found[0]


def task_run_names(client: httpx.Client, flow_run_id: str) -> list[str]:
    runs = _post(client, "/task_runs/filter", {"flow_runs": {"id": {"any_": [flow_run_id]}}, "limit": 50})
    return sorted(t["name"] for t in runs)


def artifact(client: httpx.Client, key: str) -> dict[str, Any] | None:
    found = _post(
        client,
        "/artifacts/filter",
        {"artifacts": {"key": {"any_": [key]}}, "sort": "CREATED_DESC", "limit": 1},
    )
    return found[0] if found else None


def deployment_names(client: httpx.Client) -> list[str]:
    return [d["name"] for d in _post(client, "/deployments/filter", {"limit": 20, "sort": "NAME_ASC"})]


def plan_pages(client: httpx.Client, run: str | None) -> tuple[str, list[Page]]:
    """The run id and the pages to take, each with the texts that prove it loaded."""
    pipeline = pipeline_run(client, run)
    run = run_id_of(pipeline)
    explore = subflow(client, pipeline["id"], "explore")
    shards = [n for n in task_run_names(client, explore["id"]) if n.startswith("explore:")]
    if not shards:
        raise ScreenshotError(f"the explore flow run {explore['name']} has no explore:<package> task runs")
    table = artifact(client, f"explore-{run}-apps".lower())
    summary = artifact(client, f"pipeline-{run}".lower())
    pages = [
        Page(
            "01-pipeline-run",
            f"/runs/flow-run/{pipeline['id']}?tab=SubflowRuns",
            (pipeline["name"], explore["name"]),
            f"the pipeline flow run {pipeline['name']} with its stage subflow runs",
            height=1100,
        ),
        Page(
            "02-stage-task-runs",
            f"/runs/flow-run/{explore['id']}?tab=TaskRuns",
            (explore["name"], shards[0]),
            f"the stage flow run {explore['name']}: one task run per app ({', '.join(shards)})",
            height=1000,
        ),
        Page(
            "03-stage-artifacts",
            f"/runs/flow-run/{explore['id']}?tab=Artifacts",
            (explore["name"], f"explore-{run}-apps".lower()),
            f"the artifacts of {explore['name']}: the per-app table and the progress",
            height=1000,
        ),
    ]
    if table:
        pages.append(
            Page(
                "04-table-artifact",
                f"/artifacts/artifact/{table['id']}",
                (table["key"], shards[0].split(":", 1)[1]),
                f"the table artifact {table['key']}: one row per app",
                # At 1440 px the table scrolls sideways and hides its last columns (model calls, cost).
                width=1800,
            )
        )
    if summary:
        pages.append(
            Page(
                "05-pipeline-summary",
                f"/artifacts/artifact/{summary['id']}",
                (summary["key"], f"Pipeline run {run}"),
                f"the pipeline's markdown summary artifact {summary['key']}",
            )
        )
    pages += [
        Page(
            "06-logs",
            f"/runs/flow-run/{explore['id']}?tab=Logs",
            (explore["name"], f"explore run {run}"),
            f"the Logs tab of {explore['name']}",
            height=1100,
        ),
        Page(
            "07-runs-by-tag",
            f"/runs?tags={quote(f'run:{run}')}",
            (f"{run}-explore", f"{run}-memory"),
            f"the flow runs list filtered by the tag run:{run}",
            height=1100,
        ),
    ]
    app = shards[0].split(":", 1)[1]
    pages.append(
        Page(
            "08-task-runs-by-app",
            # The runs page's Tags box filters task runs by their flow run's tags (run:, stage:),
            # not their own (app:); an app's shards are found by name, `<stage>:<package>`.
            f"/runs?tab=task-runs&tags={quote(f'run:{run}')}&task-run-search={quote(app)}",
            (shards[0],),
            f"the task runs of run {run} named after {app}: that app's shard in every stage",
            height=1000,
        )
    )
    deployments = deployment_names(client)
    if deployments:
        pages.append(Page("09-deployments", "/deployments", (deployments[0],), "the deployments"))
    return run, pages


# ---------------------------------------------------------------- the browser


def find_chromium() -> str:
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    raise ScreenshotError(
        "headless Chromium not found (looked for " + ", ".join(CHROMIUM_NAMES) + "): "
        "install the distribution's package, e.g. `apt-get install chromium`"
    )


class Browser:
    """One headless Chromium (started here, ended by ``close``) driven over DevTools."""

    def __init__(self, chromium: str, width: int, height: int) -> None:
        from websockets.sync.client import connect  # a dependency of Prefect

        self.width, self.height = width, height
        self.profile = tempfile.mkdtemp(prefix="om-ui-chromium-")
        self.proc = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--hide-scrollbars", "--remote-debugging-port=0", f"--user-data-dir={self.profile}",
             f"--window-size={width},{height}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        ws_url = self._devtools_url(time.monotonic() + 60)
        self._stack = contextlib.ExitStack()
        self.ws = self._stack.enter_context(connect(ws_url, max_size=None, open_timeout=30))
        self._id = 0
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.call("Page.enable", session=True)
        self.viewport(width, height)

    def _devtools_url(self, deadline: float) -> str:
        assert self.proc.stderr is not None
        while time.monotonic() < deadline:
            line = self.proc.stderr.readline()
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                return m.group(1)
            if not line and self.proc.poll() is not None:
                break
        self.close()
        raise ScreenshotError("chromium did not open its DevTools endpoint")

    def call(self, method: str, session: bool = False, **params: Any) -> dict[str, Any]:
        self._id += 1
        msg: dict[str, Any] = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv(timeout=60))
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise ScreenshotError(f"chromium {method}: {reply['error']}")
                return reply.get("result", {})

    def viewport(self, width: int, height: int) -> None:
        self.width = width
        self.call(
            "Emulation.setDeviceMetricsOverride",
            session=True,
            width=width,
            height=height,
            deviceScaleFactor=1,
            mobile=False,
        )

    def evaluate(self, expression: str) -> Any:
        result = self.call("Runtime.evaluate", session=True, expression=expression, returnByValue=True)
        return result.get("result", {}).get("value")

    def show(self, url: str, expect: tuple[str, ...], timeout: float) -> str:
        """Open ``url`` and poll until every text of ``expect`` shows, nothing is still loading and
        the text has stopped changing; returns the page's text."""
        self.call("Page.navigate", session=True, url=url)
        deadline = time.monotonic() + timeout
        last, text = None, ""
        while time.monotonic() < deadline:
            text = self.evaluate("document.body ? document.body.innerText : ''") or ""
            ready = all(e in text for e in expect) and not self.evaluate(LOADING_JS)
            if ready and text == last:
                return text
            last = text if ready else None
            time.sleep(0.3)
        missing = [e for e in expect if e not in text]
        raise ScreenshotError(
            f"{url} did not finish loading in {timeout:.0f}s"
            + (f" (missing {missing})" if missing else " (still loading)")
            + f"; it showed: {text[:300]!r}"
        )

    def capture(self, height: int) -> bytes:
        data = self.call(
            "Page.captureScreenshot",
            session=True,
            format="png",
            clip={"x": 0, "y": 0, "width": self.width, "height": height, "scale": 1},
        )["data"]
        return base64.b64decode(data)

    def screenshot(self, path: Path, height: int, timeout: float) -> None:
        """Capture once two captures in a row are the same picture: the run graph is a canvas that
        draws and zooms after the page's text is complete, so text alone does not say it is done."""
        deadline = time.monotonic() + timeout
        last = self.capture(height)
        while time.monotonic() < deadline:
            time.sleep(0.3)
            png = self.capture(height)
            if png == last:
                break
            last = png
        path.write_bytes(small_png(last))

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self._stack.close()
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        shutil.rmtree(self.profile, ignore_errors=True)


def small_png(png: bytes) -> bytes:
    """The screenshot as a palette PNG (a UI has few colours: a quarter of the bytes, no visible loss)."""
    from PIL import Image

    image = Image.open(io.BytesIO(png)).convert("RGB")
    out = io.BytesIO()
    image.quantize(colors=128, method=Image.Quantize.FASTOCTREE).save(out, format="PNG", optimize=True)
    return out.getvalue()


@contextlib.contextmanager
def browser(width: int, height: int) -> Iterator[Browser]:
    b = Browser(find_chromium(), width, height)
    try:
        yield b
    finally:
        b.close()


# ---------------------------------------------------------------- the script


def take(
    api: str,
    run: str | None,
    out: Path,
    *,
    only: list[str] | None = None,
    width: int = 1440,
    height: int = 800,
    timeout: float = 45.0,
) -> list[Shot]:
    """Take every page of ``run`` (None: the latest pipeline run) into ``out``, or the pages whose
    name contains one of ``only``; returns the shots and writes ``out/pages.json``."""
    chromium = find_chromium()  # before anything else: the commonest missing piece
    # Prefect's client class retries the 503s a busy SQLite server answers; a bare httpx.Client fails.
    with PrefectHttpxSyncClient(base_url=api, timeout=30) as client:
        check_server(client, api)
        base = ui_base(client, api)
        run, pages = plan_pages(client, run)
    if only:
        pages = [p for p in pages if any(o in p.name for o in only)]
        if not pages:
            raise ScreenshotError(f"no page matches --only {' '.join(only)}")
    out.mkdir(parents=True, exist_ok=True)
    shots: list[Shot] = []
    b = Browser(chromium, width, height)
    try:
        for page in pages:
            url = base + page.path
            tall = page.height or height
            started = time.monotonic()
            b.viewport(max(page.width, width), tall)
            text = b.show(url, page.expect, timeout)
            file = out / f"{page.name}.png"
            b.screenshot(file, tall, timeout)
            took = round(time.monotonic() - started, 1)
            shots.append(Shot(page.name, page.title, url, file.name, list(page.expect), took, text))
    finally:
        b.close()
    manifest = {"api": api, "run": run, "pages": [asdict(s) for s in shots]}
    (out / "pages.json").write_text(json.dumps(manifest, indent=2))
    return shots


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--api", help="Prefect API URL (default: $PREFECT_API_URL)")
    parser.add_argument("--run", help="run id (default: the latest pipeline flow run's)")
    parser.add_argument("--out", type=Path, default=Path("docs/images/operations"), help="output folder")
    parser.add_argument(
        "--only", nargs="+", metavar="PAGE", help="only the pages whose name holds one of these (e.g. logs)"
    )
    parser.add_argument("--width", type=int, default=1440)
    parser.add_argument("--height", type=int, default=800)
    parser.add_argument("--timeout", type=float, default=45.0, help="seconds a page may take to load")
    args = parser.parse_args(argv)
    try:
        shots = take(api_url(args.api), args.run, args.out, only=args.only, width=args.width,
                     height=args.height, timeout=args.timeout)  # fmt: skip
    except ScreenshotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for s in shots:
        print(f"{args.out / s.file} ({s.seconds:.0f}s): {s.title}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
