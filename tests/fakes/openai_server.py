"""A scripted OpenAI-compatible chat server on 127.0.0.1 with a request log and fault injection.

Tests drive litellm's real HTTP path against it (``openai/<name>`` + ``api_base=server.base_url``).
Faults are decided per request from a seeded hash of the request body and how often that body (or
its conversation) has been seen, so a run is deterministic whatever the thread interleaving, and
capped so that a well-behaved client with enough retries and re-asks always gets through.
"""

from __future__ import annotations

import hashlib
import json
import random
import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass(frozen=True)
class Reply:
    """One scripted answer: a chat completion with ``content``, or an HTTP error."""

    content: str | None = ""
    status: int = 200
    headers: dict[str, str] = field(default_factory=dict)
    delay: float = 0.0
    body: str | None = None  # raw body, replaces the generated one (errors, broken JSON)
    prompt_tokens: int = 11
    completion_tokens: int = 7
    finish_reason: str = "stop"


@dataclass(frozen=True)
class RecordedRequest:
    path: str
    headers: dict[str, str]
    body: dict[str, Any]
    at: float

    def header(self, name: str) -> str | None:
        """A request header by name, case-insensitively (``Authorization`` carries the API key)."""
        wanted = name.lower()
        return next((v for k, v in self.headers.items() if k.lower() == wanted), None)

    @property
    def messages(self) -> list[dict[str, Any]]:
        return self.body.get("messages", [])

    def text(self) -> str:
        """Every text part of every message, joined (for routing replies by prompt)."""
        out = []
        for message in self.messages:
            content = message.get("content")
            if isinstance(content, str):
                out.append(content)
            elif isinstance(content, list):
                out.extend(p.get("text", "") for p in content if p.get("type") == "text")
        return "\n".join(out)

    def images(self) -> list[str]:
        urls = []
        for message in self.messages:
            content = message.get("content")
            if isinstance(content, list):
                urls.extend(p["image_url"]["url"] for p in content if p.get("type") == "image_url")
        return urls


@dataclass
class Faults:
    """Fault rates per request; ``max_*`` caps keep every request answerable eventually."""

    rate_429: float = 0.0
    rate_500: float = 0.0
    rate_malformed: float = 0.0  # a reply of one of ``malformed_kinds``, picked evenly
    rate_slow: float = 0.0
    retry_after: str | None = "0"  # None: a 429 without a Retry-After header
    retry_after_ms: str | None = "5"
    slow_seconds: float = 2.0
    max_errors_per_body: int = 2  # 429/500/slow answers to one exact body before it succeeds
    max_malformed_per_conversation: int = 1
    seed: int = 0
    # truncated: the answer cut to 2/3; prose: no JSON at all; empty: an empty message;
    # wrong_shape: ``wrong_shape`` (valid JSON no prompt's schema accepts) instead of the answer.
    malformed_kinds: tuple[str, ...] = ("truncated", "prose")
    wrong_shape: str = '{"unexpected": "shape"}'
    # False: every attempt is drawn afresh, so the caps decide how many fail. True: a request is
    # doomed or spared for good (429/500/slow: by its body; malformed: by its conversation), and the
    # doomed are every ``sticky_every``-th distinct one in arrival order (with a non-zero rate for the
    # fault), so some items fail every retry and re-ask up to the caps and the others never fail,
    # whatever the data: an item-level outage.
    sticky: bool = False
    sticky_every: int = 2


def opening(messages: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The messages before the first assistant turn: what every ask of one conversation shares (a
    re-ask appends the unusable reply and a follow-up; a prompt may or may not have a system turn)."""
    for i, message in enumerate(messages):
        if message.get("role") == "assistant":
            return messages[:i]
    return messages


def _draw(seed: int, *parts: object) -> float:
    digest = hashlib.sha256(repr((seed, *parts)).encode()).digest()
    return random.Random(digest).random()


Responder = Callable[[RecordedRequest], "Reply | str"]


class FakeOpenAIServer:
    """``with FakeOpenAIServer(responder) as server: …`` — serves until the block ends."""

    def __init__(
        self,
        responder: Responder | None = None,
        *,
        faults: Faults | None = None,
        latency: float = 0.0,
        model: str = "fake-model",
    ) -> None:
        self.responder: Responder = responder or (lambda request: '{"ok": true}')
        self.faults = faults or Faults()
        self.latency = latency
        self.model = model
        self.requests: list[RecordedRequest] = []
        self.fault_log: list[str] = []
        # chat completions answered, by kind: "ok" (the responder's answer as given, the calls a
        # client pays for and keeps) or the fault injected ("429", "500", "slow", "prose", …)
        self.served: Counter[str] = Counter()
        self.in_flight = 0
        self.max_in_flight = 0
        self._scripted: list[Reply] = []
        self._lock = threading.Lock()
        self._body_seen: Counter[str] = Counter()
        self._bad_per_conversation: Counter[str] = Counter()
        self._arrival: dict[str, int] = {}  # sticky faults: body or conversation → its arrival rank
        self._stopping = threading.Event()
        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), self._handler_class())
        self._httpd.daemon_threads = True
        self._thread: threading.Thread | None = None

    # lifecycle ----------------------------------------------------------------------------------
    @property
    def port(self) -> int:
        return self._httpd.server_address[1]

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.port}/v1"

    def start(self) -> FakeOpenAIServer:
        self._thread = threading.Thread(target=self._httpd.serve_forever, name="fake-openai", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stopping.set()  # wakes handlers sleeping on a slow reply
        self._httpd.shutdown()
        self._httpd.server_close()

    def __enter__(self) -> FakeOpenAIServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # scripting ----------------------------------------------------------------------------------
    def script(self, *replies: Reply | str) -> None:
        """Answer the next requests with these, in order, before falling back to the responder."""
        with self._lock:
            self._scripted.extend(r if isinstance(r, Reply) else Reply(content=r) for r in replies)

    def reset_log(self) -> None:
        with self._lock:
            self.requests.clear()
            self.fault_log.clear()
            self.served.clear()
            self.max_in_flight = 0

    def reset_faults(self, faults: Faults | None = None) -> None:
        """New fault settings with fresh per-body and per-conversation counts (a new storm), and an
        empty log: what one run of a stage sees."""
        with self._lock:
            self.faults = faults or Faults()
            self._body_seen.clear()
            self._bad_per_conversation.clear()
            self._arrival.clear()
        self.reset_log()

    # request handling ---------------------------------------------------------------------------
    def _decide(self, request: RecordedRequest, raw: bytes) -> Reply:
        f = self.faults
        body_key = hashlib.sha256(raw).hexdigest()
        conversation = json.dumps(opening(request.messages), sort_keys=True)
        conv_key = hashlib.sha256(conversation.encode()).hexdigest()
        with self._lock:
            if self._scripted:
                return self._scripted.pop(0)
            seen = self._body_seen[body_key]
            self._body_seen[body_key] += 1

            def hit(rate: float, key: str, *parts: object) -> bool:
                if rate <= 0:
                    return False
                if f.sticky:  # ranks count only the keys of the faults that are on
                    rank = self._arrival.setdefault(key, len(self._arrival) + 1)
                    return rank % f.sticky_every == 0
                return _draw(f.seed, key, *parts) < rate

            if seen < f.max_errors_per_body:
                if hit(f.rate_429, body_key, seen, "429"):
                    limited = Reply(
                        status=429, headers=self._retry_headers(), body=_error_body("rate limited", 429)
                    )
                    return self._fault("429", limited)
                if hit(f.rate_500, body_key, seen, "500"):
                    return self._fault("500", Reply(status=500, body=_error_body("internal error", 500)))
                if hit(f.rate_slow, body_key, seen, "slow"):
                    return self._fault("slow", Reply(content='{"ok": true}', delay=f.slow_seconds))
            malformed = None
            if self._bad_per_conversation[conv_key] < f.max_malformed_per_conversation and hit(
                f.rate_malformed, conv_key if f.sticky else body_key, "bad"
            ):
                self._bad_per_conversation[conv_key] += 1
                kinds = f.malformed_kinds
                malformed = kinds[min(int(_draw(f.seed, body_key, "kind") * len(kinds)), len(kinds) - 1)]
                self.fault_log.append(malformed)
        answer = self.responder(request)
        reply = answer if isinstance(answer, Reply) else Reply(content=answer)
        if malformed == "truncated" and reply.content:
            reply = Reply(content=reply.content[: max(1, len(reply.content) * 2 // 3)])
        elif malformed == "prose":
            reply = Reply(content="Sure! I looked at the screen carefully and everything seems fine to me.")
        elif malformed == "empty":
            reply = Reply(content="")
        elif malformed == "wrong_shape":
            reply = Reply(content=f.wrong_shape)
        with self._lock:
            self.served[malformed or ("ok" if reply.status == 200 else str(reply.status))] += 1
        return reply

    def _fault(self, kind: str, reply: Reply) -> Reply:
        """Log and count an injected fault (the caller holds the lock)."""
        self.fault_log.append(kind)
        self.served[kind] += 1
        return reply

    def _retry_headers(self) -> dict[str, str]:
        headers = {}
        if self.faults.retry_after is not None:
            headers["Retry-After"] = self.faults.retry_after
        if self.faults.retry_after_ms is not None:
            headers["retry-after-ms"] = self.faults.retry_after_ms
        return headers

    def _handler_class(self) -> type[BaseHTTPRequestHandler]:
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"
            # Headers and body go out in two writes; without this, Nagle + delayed ACK add ~40 ms.
            disable_nagle_algorithm = True

            def log_message(self, format: str, *args: Any) -> None:  # quiet test output
                pass

            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length", "0"))
                raw = self.rfile.read(length)
                try:
                    body = json.loads(raw or b"{}")
                except json.JSONDecodeError:
                    body = {}
                request = RecordedRequest(self.path, dict(self.headers.items()), body, time.monotonic())
                with server._lock:
                    server.requests.append(request)
                if self.path.rstrip("/").endswith("/embeddings"):
                    self._send(Reply(body=json.dumps(_embeddings(body))), body)
                    return
                if not self.path.rstrip("/").endswith("/chat/completions"):
                    self._send(Reply(status=404, body=_error_body("no such route", 404)), body)
                    return
                reply = server._decide(request, raw)
                with server._lock:
                    server.in_flight += 1
                    server.max_in_flight = max(server.max_in_flight, server.in_flight)
                try:
                    wait = server.latency + reply.delay
                    if wait and server._stopping.wait(wait):
                        return
                    self._send(reply, body)
                finally:
                    with server._lock:
                        server.in_flight -= 1

            def _send(self, reply: Reply, body: dict[str, Any]) -> None:
                if reply.body is not None:
                    payload = reply.body.encode()
                else:
                    payload = json.dumps(_completion(reply, body.get("model", server.model))).encode()
                try:
                    self.send_response(reply.status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(payload)))
                    for name, value in reply.headers.items():
                        self.send_header(name, value)
                    self.end_headers()
                    self.wfile.write(payload)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (a timeout test); nothing to answer

        return Handler


def _embeddings(body: dict[str, Any]) -> dict[str, Any]:
    """Deterministic 16-dim vectors from each text's sha256, so equal texts get equal vectors."""
    texts = body.get("input") or []
    texts = [texts] if isinstance(texts, str) else texts
    data = []
    for i, text in enumerate(texts):
        digest = hashlib.sha256(str(text).encode()).digest()
        data.append({"object": "embedding", "index": i, "embedding": [b / 255 - 0.5 for b in digest[:16]]})
    return {
        "object": "list",
        "data": data,
        "model": body.get("model", "fake"),
        "usage": {"prompt_tokens": len(texts), "total_tokens": len(texts)},
    }


def _error_body(message: str, status: int) -> str:
    kind = {429: "rate_limit_error", 500: "server_error"}.get(status, "invalid_request_error")
    return json.dumps({"error": {"message": message, "type": kind, "code": status}})


def _completion(reply: Reply, model: str) -> dict[str, Any]:
    return {
        "id": "chatcmpl-fake",
        "object": "chat.completion",
        "created": int(time.time()),
        "model": model,
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": reply.content},
                "finish_reason": reply.finish_reason,
            }
        ],
        "usage": {
            "prompt_tokens": reply.prompt_tokens,
            "completion_tokens": reply.completion_tokens,
            "total_tokens": reply.prompt_tokens + reply.completion_tokens,
        },
    }
