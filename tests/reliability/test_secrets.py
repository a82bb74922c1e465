"""Secrets and exposure (issue 17 item 4): a key given by env reaches the model server and nothing else
(a planted-key scan over every byte a pipeline run leaves); every server the project starts listens on
127.0.0.1 only; nothing deserialises stored data (no pickle, marshal, eval, unsafe YAML or torch.load)."""

from __future__ import annotations

import ast
import base64
import contextlib
import json
import os
import socket
import subprocess
import sys
import time
import urllib.parse
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest

from openmobile_core.sim.adb.server import FakeAdbServer, sim_androids
from tests.fakes.openai_server import FakeOpenAIServer

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("openmobile_core", "openmobile_cli", "tasks", "flows", "deploy", "benchmarks", "tests")


# --- no deserialisation of stored data ----------------------------------------------------------------
# Modules whose load functions run code from the bytes they read.
UNSAFE_MODULES = {"pickle", "cPickle", "_pickle", "marshal", "shelve", "dill", "cloudpickle", "joblib"}
CALLS = {"eval", "exec", "builtins.eval", "builtins.exec", "yaml.unsafe_load", "yaml.full_load"}
CALLS |= {"pandas.read_pickle", "pd.read_pickle"}
# The simulator's in-process copies of its own state objects: pickle as a fast deep copy of objects it
# built itself, on bytes that never leave the process and are never stored (SimDevice.snapshot() hands
# out a name, not these bytes). Each entry says why; a new use anywhere else fails the test.
ALLOWED = {
    ("openmobile_core/sim/phone.py", "pickle"): "Phone.snapshot/restore: the phone's state, in memory",
    ("openmobile_core/sim/adb/android.py", "pickle"): "the fake adb's app-data copies, in the fake's memory",
    ("openmobile_core/rollout/search.py", "pickle"): "planner search states and their digests, in memory",
}


def _py_files() -> Iterator[Path]:
    for top in SOURCES:
        yield from sorted((ROOT / top).rglob("*.py"))


def _kw(call: ast.Call, name: str) -> ast.expr | None:
    return next((k.value for k in call.keywords if k.arg == name), None)


def _dotted(node: ast.expr) -> str:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
    return ".".join(reversed(parts))


def unsafe_uses(path: Path, source: str) -> list[tuple[str, int, str]]:
    """(module or function, line, what) for every deserialising import or call in ``source``."""
    found = []
    for node in ast.walk(ast.parse(source, filename=str(path))):
        if isinstance(node, ast.Import):
            found += [(a.name.split(".")[0], node.lineno, f"import {a.name}") for a in node.names
                      if a.name.split(".")[0] in UNSAFE_MODULES]  # fmt: skip
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in UNSAFE_MODULES:
            found.append((node.module.split(".")[0], node.lineno, f"from {node.module} import …"))
        elif isinstance(node, ast.Call):
            name = _dotted(node.func)
            if name in CALLS:
                found.append((name, node.lineno, f"{name}(…)"))
            elif name == "yaml.load":
                loader = _kw(node, "Loader") or (node.args[1] if len(node.args) > 1 else None)
                if loader is None or not _dotted(loader).endswith(("SafeLoader", "CSafeLoader")):
                    found.append((name, node.lineno, "yaml.load without SafeLoader"))
            elif name == "torch.load":
                weights = _kw(node, "weights_only")
                if not (isinstance(weights, ast.Constant) and weights.value is True):
                    found.append((name, node.lineno, "torch.load without weights_only=True"))
            elif name.endswith(("np.load", "numpy.load")):
                allow = _kw(node, "allow_pickle")
                if isinstance(allow, ast.Constant) and allow.value is True:
                    found.append((name, node.lineno, "numpy.load(allow_pickle=True)"))
    return found


def test_the_detector_finds_what_it_looks_for():
    bad = (
        "import pickle\nfrom marshal import loads\nimport yaml, torch, numpy as np\n"
        "eval('1')\nexec('x=1')\nyaml.load(s)\nyaml.load(s, Loader=yaml.FullLoader)\nyaml.unsafe_load(s)\n"
        "torch.load(f)\nnp.load(f, allow_pickle=True)\n"
    )
    kinds = [what for _, _, what in unsafe_uses(Path("bad.py"), bad)]
    assert len(kinds) == 9, kinds
    good = "import yaml, torch\nyaml.safe_load(s)\nyaml.load(s, Loader=yaml.SafeLoader)\ntorch.load(f, weights_only=True)\nImage.eval(im, f)\n"
    assert unsafe_uses(Path("good.py"), good) == []


def test_no_pickle_marshal_eval_or_unsafe_load_anywhere():
    found: dict[tuple[str, str], list[str]] = {}
    for path in _py_files():
        rel = str(path.relative_to(ROOT))
        if rel == "tests/reliability/test_secrets.py":
            continue  # this file names them on purpose
        for module, line, what in unsafe_uses(path, path.read_text(encoding="utf-8")):
            found.setdefault((rel, module), []).append(f"{rel}:{line}: {what}")
    unexpected = {k: v for k, v in found.items() if k not in ALLOWED}
    assert not unexpected, "deserialisation outside the allowed in-memory copies:\n" + "\n".join(
        line for lines in unexpected.values() for line in lines
    )
    stale = set(ALLOWED) - set(found)
    assert not stale, f"allowed uses that no longer exist (drop them from ALLOWED): {sorted(stale)}"
    # The allowed ones are in-memory copies: none of those modules touches the store or a file.
    for rel, _module in ALLOWED:
        text = (ROOT / rel).read_text(encoding="utf-8")
        assert "openmobile_core.store" not in text and "open(" not in text and "write_bytes" not in text, rel
    # The device's snapshot token is a name, not state: restoring it deserialises nothing.
    from openmobile_core.device.sim import SimDevice
    from openmobile_core.errors import DeviceError

    device = SimDevice()
    token = device.snapshot()
    assert token.startswith(b"sim-snapshot:sim-0:") and len(token) < 64
    device.launch_app("org.tasks")
    device.restore(token)
    assert device.foreground().package != "org.tasks"
    with pytest.raises(DeviceError, match="unknown snapshot token"):
        device.restore(b"\x80\x04\x95 a pickle from somewhere")


def test_prefect_never_loads_a_persisted_task_result():
    """Prefect pickles results it persists and unpickles them on a cache hit: every task opts out."""
    for path in sorted((ROOT / "tasks").rglob("*.py")) + sorted((ROOT / "flows").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.keyword) and node.arg == "persist_result":
                assert isinstance(node.value, ast.Constant) and node.value.value is False, path
            if isinstance(node, ast.Call) and _dotted(node.func) == "task":
                policy = _kw(node, "cache_policy")
                assert policy is not None and _dotted(policy) == "NO_CACHE", f"{path}:{node.lineno}"


# --- loopback only ------------------------------------------------------------------------------------
def listening(port: int) -> set[str]:
    """The local addresses a TCP socket LISTENs on at ``port`` (from /proc/net/tcp and tcp6)."""
    found = set()
    for name, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        with contextlib.suppress(FileNotFoundError), open(name) as fh:
            for line in fh.readlines()[1:]:
                fields = line.split()
                local, state = fields[1], fields[3]
                addr, _, hexport = local.partition(":")
                if state != "0A" or int(hexport, 16) != port:
                    continue
                raw = bytes.fromhex(addr)
                if width == 8:
                    found.add(socket.inet_ntop(socket.AF_INET, raw[::-1]))
                else:  # four little-endian 32-bit words
                    words = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
                    found.add(socket.inet_ntop(socket.AF_INET6, words))
    return found


def other_local_addresses() -> list[str]:
    """Addresses of this host other than 127.0.0.1 that a socket could reach: another loopback address
    (Linux routes all of 127/8 to lo) and the host's own interface address when it has one."""
    out = ["127.0.0.2"]
    with contextlib.suppress(OSError):
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        probe.connect(("192.0.2.1", 9))  # TEST-NET: no packet is sent, it only picks the route's source
        address = probe.getsockname()[0]
        probe.close()
        if not address.startswith("127."):
            out.append(address)
    return out


def assert_loopback_only(port: int, what: str) -> None:
    addresses = listening(port)
    assert addresses == {"127.0.0.1"}, f"{what} listens on {addresses or 'nothing'} at port {port}"
    with socket.create_connection(("127.0.0.1", port), timeout=5):
        pass
    for address in other_local_addresses():
        with pytest.raises(OSError), socket.create_connection((address, port), timeout=2):
            pass


def test_the_fake_adb_server_and_its_uiautomator_rpc_listen_on_loopback_only():
    with FakeAdbServer(sim_androids(1)) as server:
        assert_loopback_only(server.port, "the fake adb server")
        # The uiautomator RPC has no listener of its own: it is reached through adb forwarding on the
        # same port (sim/adb/uiautomator_rpc.py), so this port is every socket the fake phone opens.
        assert server.port


def test_openmobile_sim_serve_listens_on_loopback_by_default(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(
        [sys.executable, "-m", "openmobile_cli.main", "sim", "serve", "--devices", "1", "--adb-port", str(port)],
        env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while not listening(port):
            assert proc.poll() is None and time.monotonic() < deadline, (
                proc.stdout.read() if proc.stdout else ""
            )
            time.sleep(0.2)
        assert_loopback_only(port, "`openmobile sim serve`")
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def test_the_fake_model_server_listens_on_loopback_only():
    with FakeOpenAIServer(lambda request: "ok") as server:
        assert_loopback_only(server.port, "the fake OpenAI server")


def test_the_tests_prefect_server_listens_on_loopback_only(prefect_server):
    from prefect.settings import PREFECT_API_URL

    url = urllib.parse.urlparse(PREFECT_API_URL.value())
    assert url.hostname == "127.0.0.1"
    assert_loopback_only(url.port, "the session's Prefect test server")


@pytest.mark.exhaustive
def test_the_real_prefect_server_of_the_tests_listens_on_loopback_only(tmp_path):
    from tests.fakes.prefect_server import running_server

    with running_server(tmp_path) as server:
        assert_loopback_only(
            urllib.parse.urlparse(server.api_url).port, "`prefect server start` of the tests"
        )


# --- the planted key ----------------------------------------------------------------------------------
def planted_forms(key: str) -> list[bytes]:
    """The key as bytes, base64 (standard and URL-safe, of the key alone and of a Bearer header) and
    URL-encoded: the forms a leak takes in a log line, a header dump or a URL."""
    forms = {key, base64.b64encode(key.encode()).decode(), base64.urlsafe_b64encode(key.encode()).decode()}
    forms |= {base64.b64encode(f"Bearer {key}".encode()).decode(), urllib.parse.quote(key, safe="")}
    forms |= {urllib.parse.quote_plus(f"Bearer {key}")}
    # base64 of a key inside a longer text starts at any of 3 offsets: its middle part shows in each
    forms.add(base64.b64encode(key.encode()).decode()[:-4])
    for pad in ("a", "ab"):
        forms.add(base64.b64encode((pad + key).encode()).decode()[4:-4])
    return sorted({f.encode() for f in forms})


def scan(roots: list[Path], key: str) -> list[str]:
    """Every file under ``roots`` holding any form of ``key`` (with the form that matched)."""
    forms = planted_forms(key)
    hits = []
    for root in roots:
        files = [root] if root.is_file() else [p for p in root.rglob("*") if p.is_file()]
        for path in files:
            data = path.read_bytes()
            hits += [f"{path}: {form[:24]!r}…" for form in forms if form in data]
    return hits


def test_the_scan_finds_every_form_it_looks_for(tmp_path):
    key = f"sk-planted-{uuid.uuid4()}"
    for i, form in enumerate(planted_forms(key)):
        (tmp_path / f"f{i}").write_bytes(b"prefix " + form + b" suffix")
    assert len(scan([tmp_path], key)) >= len(planted_forms(key))
    (tmp_path / "b64").write_bytes(base64.b64encode(f'{{"auth": "Bearer {key}"}}'.encode()))
    assert any("b64" in hit for hit in scan([tmp_path / "b64"], key))


PLANTED_ENV = "OM_RELIABILITY_PLANTED_KEY"  # not an OPENMOBILE_ variable: only api_key_env names it
PIPELINE_APP = "com.arduia.expense"


def _kind(request) -> str:
    text = request.text().lower()
    if "you judge whether a gui agent completed a task" in text:
        return "judge:success"
    return "judge:scores" if "reasonableness" in text else "annotator"


def _reply(request) -> str:
    """The judge's verdict or scores, or the annotator's elements, by the prompt the request carries."""
    from tests.fakes.llm import elements_reply, scores_reply

    kind = _kind(request)
    if kind == "judge:success":
        return json.dumps({"success": True, "reason": "the final screen shows it"})
    return scores_reply(request) if kind == "judge:scores" else elements_reply(request)


def _server_records() -> str:
    """Everything the Prefect server holds about the pipeline run and its subflows, read through its
    API: flow runs (parameters, state messages), task runs, logs and artifacts, as one text."""
    import asyncio

    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, LogFilter, LogFilterFlowRunId

    async def fetch() -> str:
        async with get_client() as client:
            runs = await client.read_flow_runs()
            ids = [r.id for r in runs]
            logs = await client.read_logs(log_filter=LogFilter(flow_run_id=LogFilterFlowRunId(any_=ids)))
            artifacts = await client.read_artifacts(artifact_filter=ArtifactFilter())
            task_runs = await client.read_task_runs()
            parts = [r.model_dump_json() for r in runs] + [t.model_dump_json() for t in task_runs]
            parts += [log.model_dump_json() for log in logs] + [a.model_dump_json() for a in artifacts]
            assert any(r.name.startswith("secret-pipeline") for r in runs) and logs and artifacts
            return "\n".join(parts)

    return asyncio.run(fetch())


def _server_database() -> list[Path]:
    """The test server's own database files (SQLite), when it keeps one on disk."""
    from prefect.settings import get_current_settings

    url = str(get_current_settings().server.database.connection_url or "")
    path = Path(url.split("///", 1)[1]) if "sqlite" in url and "///" in url else None
    return [p for p in (path, Path(f"{path}-wal") if path else None) if p is not None and p.is_file()]


def test_a_key_given_by_env_reaches_the_model_server_and_nothing_else(prefect_server, tmp_path):
    """`openmobile run` in its own process (the key only in its environment, its stdout and stderr
    captured with every logger at DEBUG, litellm's included), on the session's Prefect server."""
    import yaml
    from prefect.settings import PREFECT_API_URL

    key = f"sk-planted-{uuid.uuid4()}"
    data = tmp_path / "data"
    with FakeOpenAIServer(_reply) as server:
        role = {"model": "openai/fake-vlm", "api_base": server.base_url, "api_key_env": PLANTED_ENV,
                "max_retries": 1, "timeout": 30.0}  # fmt: skip
        config = tmp_path / "openmobile.yaml"
        config.write_text(
            yaml.safe_dump(
                {
                    "data_dir": str(data),
                    "devices": {"spec": "sim:1"},
                    "explore": {"steps": 4},
                    "models": {"annotator": role, "judge": role},
                    "synthesis": {"max_screens_per_app": 2},
                    "rollout": {"max_steps": 8, "planner_budget": 200},
                    "export": {"min_success": "any"},  # a failed episode still becomes a dataset
                    "analysis": {"coverage_points": 2, "coverage_repeats": 1},
                    "orchestration": {"retries": 0, "retry_delay": 0.0},
                }
            )
        )
        env = {
            **{k: v for k, v in os.environ.items() if not k.startswith("OPENMOBILE_")},
            "PYTHONPATH": str(ROOT),
            PLANTED_ENV: key,
            "PREFECT_API_URL": PREFECT_API_URL.value(),
            "PREFECT_LOGGING_LEVEL": "DEBUG",
            "PREFECT_LOGGING_HANDLERS_CONSOLE_LEVEL": "DEBUG",
            "LITELLM_LOG": "DEBUG",
        }
        proc = subprocess.run(
            [sys.executable, "-m", "openmobile_cli.main", "--config", str(config), "run", "--run", "secret",
             "--sessions", "1", "--apps", PIPELINE_APP, "--strategy", "expert"],
            env=env, cwd=tmp_path, capture_output=True, timeout=1200,
        )  # fmt: skip
        (tmp_path / "stdout.txt").write_bytes(proc.stdout)
        (tmp_path / "stderr.txt").write_bytes(proc.stderr)
        assert proc.returncode == 0, (
            proc.stdout.decode(errors="replace")[-3000:] + proc.stderr.decode(errors="replace")[-3000:]
        )
        # The test could fail: the key really went out, on every request, from every model-backed step.
        kinds = {_kind(r) for r in server.requests}
        assert kinds == {"judge:success", "judge:scores", "annotator"}, kinds
        assert all(r.header("Authorization") == f"Bearer {key}" for r in server.requests)
    (tmp_path / "prefect-api.json").write_text(_server_records())
    for stage in ("export", "analysis", "report"):
        assert any(p.is_file() for p in (data / stage).rglob("*")), f"the {stage} step wrote nothing"
    assert (data / "openmobile.duckdb").is_file() and any((data / "blobs").rglob("*.png"))
    assert len(proc.stderr) > 10_000  # the DEBUG logs really were captured
    roots = [data, tmp_path / "stdout.txt", tmp_path / "stderr.txt", tmp_path / "prefect-api.json"]
    assert scan([*roots, *_server_database()], key) == []
