"""Test-side launcher: run ``openmobile`` with a deterministic SIGKILL point installed in the process.

``python tests/reliability/killer.py [--hash-embedder] <point-spec> -- <openmobile args>`` wraps a few
methods of the production code in this process only (the code on disk is untouched), then runs
``openmobile_cli.main`` as the console script would. The hooks count events; the point spec says at
which event the process kills itself with ``SIGKILL`` (no handler, no ``finally``, no flush: what
``kill -9`` or the OOM killer does). A point is ``KIND:N`` (the N-th event of its kind in the process)
or ``KIND:N@STAGE`` (the N-th within pipeline step STAGE):

- ``count:FILE``: kill nothing; append one JSON line per event (kind, index, stage, index in the
  stage, caller, time), so a first clean run tells how many events each stage makes and where;
- ``after:N`` / ``before:N``: right after the N-th committed outermost ``Store.transaction``, or right
  before its ``COMMIT`` (every statement ran, nothing is committed: mid-transaction);
- ``blob-write:N``: inside the N-th ``BlobStore.put`` that writes a file, half its bytes in the
  temporary file; ``blob-rename:N``: the temporary file complete and synced, before its rename;
- ``export-write:N``: right after the N-th file of an export is written into its temporary folder;
  ``export-swap:N``: inside the N-th publication of an export over an earlier one, after the earlier
  one was moved aside and before the new one is renamed into place (no export at ``out``);
- ``report-page:N``: right after the N-th page of the HTML report is written into its build folder;
  ``report-swap:N``: inside the N-th deletion of an earlier report, its marker file and a page already
  deleted (``shutil.rmtree`` part way through it).

Every killed process also writes its count log when given ``--log FILE`` before the point spec.
``--hash-embedder`` swaps the embedding model for a hash of each text (``CallableEmbedder`` named
``test:sha256``): loading MiniLM costs a process ~15 s of CPU, which a list of short killed processes
cannot afford; what is under test is resume, not retrieval quality.

The stage of an event is the pipeline step being run (``flows.pipeline.stage_tags``), ``setup`` before
the first one. Counting starts at process start, so global indexes count a new store's migrations.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

# Point kind → the event it counts.
COUNTED = {
    "after": "commit",
    "before": "commit",
    "blob-write": "blob",
    "blob-rename": "blob",
    "export-write": "export-file",
    "export-swap": "export-swap",
    "report-page": "report-page",
    "report-swap": "report-swap",
}
USAGE = "usage: killer.py [--hash-embedder] [--log FILE] <count:FILE | KIND:N[@STAGE]> -- <openmobile args>"


class Points:
    """This process's event counters, and the one point at which it dies (or none: count only)."""

    def __init__(self, spec: str, log: Path | None = None) -> None:
        kind, _, arg = spec.partition(":")
        arg, _, stage = arg.partition("@")
        self.log = log
        self.kind: str | None = None
        self.n = 0
        self.at_stage = stage or None
        if kind == "count":
            self.log = Path(arg)
        elif kind in COUNTED and arg.isdigit() and int(arg) >= 1:
            self.kind, self.n = kind, int(arg)
        else:
            raise SystemExit(f"killer: bad point spec {spec!r}; {USAGE}")
        self.stage = "setup"
        self._counts: dict[tuple[str, str], int] = {}
        self._lock = threading.Lock()
        self._started = time.monotonic()

    def event(self, event: str) -> tuple[int, int]:
        """Count one ``event``: (its index in the process, its index in the current stage)."""
        with self._lock:
            total = self._counts[(event, "*")] = self._counts.get((event, "*"), 0) + 1
            local = self._counts[(event, self.stage)] = self._counts.get((event, self.stage), 0) + 1
            if self.log is not None:
                line = {"kind": event, "index": total, "stage": self.stage, "in_stage": local}
                line.update(site=_site(), t=round(time.monotonic() - self._started, 3))
                with self.log.open("a") as fh:
                    fh.write(json.dumps(line) + "\n")
        return total, local

    def is_point(self, kind: str, index: tuple[int, int]) -> bool:
        if self.kind != kind:
            return False
        if self.at_stage is None:
            return index[0] == self.n
        return self.stage == self.at_stage and index[1] == self.n

    def hit(self, kind: str, index: tuple[int, int]) -> None:
        """Die here when ``(kind, index)`` is this process's point."""
        if self.is_point(kind, index):
            self.die(kind, index)

    def die(self, kind: str, index: tuple[int, int]) -> None:
        sys.stderr.write(f"killer: SIGKILL at {kind} #{index[0]} (#{index[1]} of stage {self.stage})\n")
        sys.stderr.flush()
        os.kill(os.getpid(), signal.SIGKILL)


def _site() -> str:
    """The production function that opened the transaction / wrote the file (the first frame outside
    the store plumbing, contextlib and this file)."""
    skip = ("contextlib.py", "killer.py", "store/db.py", "store/blobs.py", "export/run.py", "report/site.py")
    for frame in reversed(traceback.extract_stack(limit=14)[:-2]):
        if not frame.filename.endswith(skip):
            return f"{Path(frame.filename).stem}.{frame.name}"
    return "?"


def install(points: Points) -> None:
    """Wrap the production methods the points count (in this process only)."""
    import flows.pipeline as pipeline
    from openmobile_core.export import run as export_run
    from openmobile_core.report import site as report_site
    from openmobile_core.store import blobs
    from openmobile_core.store.db import Store

    original_transaction = Store.transaction

    @contextlib.contextmanager
    def transaction(self: Store) -> Iterator[Any]:
        outer = not getattr(self._local, "depth", 0)
        with original_transaction(self) as cur:
            yield cur
            if outer:  # the body ran without raising: the COMMIT comes next
                index = points.event("commit")
                points.hit("before", index)
        if outer:
            points.hit("after", index)

    Store.transaction = transaction  # type: ignore[method-assign]

    # BlobStore.put writes through ``os.fdopen`` then ``os.replace`` of its module's ``os``: a proxy of
    # that one name reaches inside the real put (every other module keeps the real ``os``).
    class BlobOs:
        pending: tuple[int, int] | None = None

        def __getattr__(self, name: str) -> Any:
            return getattr(os, name)

        @staticmethod
        def fdopen(fd: int, mode: str = "r", *args: Any, **kwargs: Any) -> Any:
            fh = os.fdopen(fd, mode, *args, **kwargs)
            index = points.event("blob")
            if points.is_point("blob-write", index):
                real_write = fh.write

                def write(data: bytes) -> int:
                    real_write(data[: len(data) // 2])
                    fh.flush()
                    os.fsync(fh.fileno())
                    points.die("blob-write", index)
                    return 0

                fh.write = write
            elif points.is_point("blob-rename", index):
                BlobOs.pending = index
            return fh

        @staticmethod
        def replace(src: Any, dst: Any) -> None:
            if BlobOs.pending is not None:
                points.die("blob-rename", BlobOs.pending)
            os.replace(src, dst)

    blobs.os = BlobOs()  # type: ignore[assignment]

    def written(call):
        def wrapper(path: Path, *args: Any, **kwargs: Any) -> None:
            call(path, *args, **kwargs)
            points.hit("export-write", points.event("export-file"))

        return wrapper

    export_run._write_json = written(export_run._write_json)
    export_run._write_samples = written(export_run._write_samples)
    original_publish = export_run._publish

    def publish(tmp: Path, out: Path) -> None:
        index = points.event("export-swap")
        if points.is_point("export-swap", index) and out.exists() and any(out.iterdir()):
            # The real _publish's first move (its old folder's name included), then death before its second.
            out.rename(out.with_name(f".{out.name}.old-{tmp.name}"))
            points.die("export-swap", index)
        original_publish(tmp, out)

    export_run._publish = publish

    original_render = report_site._Site.render

    def render(self: Any, *args: Any, **kwargs: Any) -> None:
        original_render(self, *args, **kwargs)
        points.hit("report-page", points.event("report-page"))

    report_site._Site.render = render

    class ReportShutil:
        def __getattr__(self, name: str) -> Any:
            import shutil

            return getattr(shutil, name)

        @staticmethod
        def rmtree(path: Any, *args: Any, **kwargs: Any) -> None:
            import shutil

            path = Path(path)
            # The earlier report (a folder with the marker) being deleted, where it stands or once
            # moved aside; the new report's build folder is removed only when a build failed.
            if not path.name.endswith(".building") and (path / report_site.MARKER_FILE).is_file():
                index = points.event("report-swap")
                if points.is_point("report-swap", index):
                    # rmtree removes entries in directory order: the marker among the first ones.
                    (path / report_site.MARKER_FILE).unlink()
                    for page in sorted(path.glob("*.html"))[:1]:
                        page.unlink()
                    points.die("report-swap", index)
            shutil.rmtree(path, *args, **kwargs)

    report_site.shutil = ReportShutil()  # type: ignore[assignment]

    original_tags = pipeline.stage_tags

    @contextlib.contextmanager
    def stage_tags(run: str, stage: str) -> Iterator[None]:
        points.stage = stage
        with original_tags(run, stage):
            yield

    pipeline.stage_tags = stage_tags


def hash_embed(texts: list[str]) -> list[list[float]]:
    """A 32-dim vector of each text's sha256 bytes: deterministic, distinct texts far apart."""
    return [[b / 255 - 0.5 for b in hashlib.sha256(t.encode()).digest()] for t in texts]


def install_hash_embedder() -> None:
    import tasks.runtime as runtime
    from openmobile_core.memory.embed import CallableEmbedder

    def make_embedder(model: str, *, batch_size: int = 64, **_: Any) -> CallableEmbedder:
        return CallableEmbedder("test:sha256", hash_embed, batch_size=batch_size, dim=32)

    runtime.make_embedder = make_embedder


def _repo_on_path() -> None:
    root = Path(__file__).resolve().parents[2]
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))


def main(argv: list[str]) -> None:
    hashed, log = False, None
    while argv and argv[0] in ("--hash-embedder", "--log"):
        if argv[0] == "--hash-embedder":
            hashed, argv = True, argv[1:]
        else:
            log, argv = Path(argv[1]), argv[2:]
    if len(argv) < 2 or argv[1] != "--":
        raise SystemExit(USAGE)
    points = Points(argv[0], log)
    _repo_on_path()
    sys.argv = ["openmobile", *argv[2:]]
    from openmobile_cli import main as cli  # after sys.path: the repo this file belongs to

    install(points)
    if hashed:
        install_hash_embedder()
    cli.main()


def zygote(preload_litellm: bool) -> None:
    """``--zygote``: import the CLI, the flows and Prefect once, then for each JSON request line on
    stdin (``{"argv": [...], "log": FILE, "cwd": DIR}``) fork a child that runs ``main(argv)`` with its
    output in FILE, wait for it, and answer ``{"returncode": rc}`` (``-9`` when it was SIGKILLed).

    Each child is a separate process as ``kill -9`` sees it (its own store connection, threads, Prefect
    client; nothing of it is open in the zygote, which holds no thread at the fork); what it does not
    pay is the ~5 s of CPU that importing costs a fresh interpreter, which a list of short killed
    processes would otherwise spend mostly on imports."""
    _repo_on_path()
    import flows.pipeline
    import flows.rerun  # noqa: F401
    import openmobile_cli.main  # noqa: F401
    import tasks.runtime  # noqa: F401

    if preload_litellm:
        import litellm  # noqa: F401
    if threading.active_count() != 1:
        raise SystemExit(f"killer: zygote has threads after its imports: {threading.enumerate()}")
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:  # the child: never returns
            code = 1
            try:
                out = os.open(request["log"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
                os.dup2(out, 1)
                os.dup2(out, 2)
                os.dup2(os.open(os.devnull, os.O_RDONLY), 0)  # the request pipe is the zygote's
                os.chdir(request["cwd"])
                main(list(request["argv"]))
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            except BaseException:
                traceback.print_exc()
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        rc = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
        sys.stdout.write(json.dumps({"returncode": rc}) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    if sys.argv[1:2] == ["--zygote"]:
        zygote(preload_litellm="--litellm" in sys.argv[2:])
    else:
        main(sys.argv[1:])
