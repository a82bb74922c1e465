"""kill -9 and resume: the pipeline process SIGKILLed at seeded points in every stage, then run again
(``openmobile run`` with the same run id, or ``openmobile rerun --failed``), ends with the data of an
uninterrupted run (``diff_data_dirs``, blobs included), the same export, analysis and report files,
the same model calls, and no half-written folder left behind.

Every process is ``tests/reliability/killer.py`` (the real CLI with a counting hook; see its doc) on a
small budget: 2 apps, ``sim:2``, 1 session of 4 steps, expert rollouts with a small planner budget.
The default run plays two seeded chains of points (each link a process killed at its point, the next
one resuming the same data dir) against one clean reference run; ``--exhaustive`` also plays every
point on its own from a fresh data dir, a seeded sweep over each stage's commit counts, a variant
with model roles on the fake OpenAI server, and a Prefect worker killed mid-shard.
"""

from __future__ import annotations

import json
import os
import random
import re
import select
import signal
import subprocess
import sys
import threading
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from openmobile_core.store import Store
from tests.fakes.openai_server import FakeOpenAIServer
from tests.fakes.prefect_server import base_env
from tests.reliability.datadiff import diff_data_dirs
from tests.reliability.killer import COUNTED

# A chain is one module fixture of ~10 processes: on a loaded machine it outlasts the 600 s default.
pytestmark = [pytest.mark.prefect, pytest.mark.slow, pytest.mark.timeout(1800)]

ROOT = Path(__file__).resolve().parents[2]
KILLER = ROOT / "tests" / "reliability" / "killer.py"
RUN = "k9"
APPS = "com.arduia.expense,org.tasks"
SEED = 9  # the points' seed (the run's own seed is the config's: 0)
STAGES = ("explore", "memory", "synthesize", "rollout", "export", "analyze", "report")
CONFIG = {
    "devices": {"spec": "sim:2"},
    "explore": {"steps": 4},
    "synthesis": {"max_screens_per_app": 2},
    "rollout": {"planner_budget": 300, "max_steps": 8},
    "export": {"min_success": "any"},  # the small budget's expert rarely succeeds: export every trajectory
    "analysis": {"coverage_points": 2, "coverage_repeats": 1},
    "orchestration": {"retries": 0, "retry_delay": 0},
}
RUN_ARGS = ("run", "--run", RUN, "--sessions", "1", "--apps", APPS, "--strategy", "expert")
RERUN_ARGS = ("rerun", "--failed", "--run", RUN)
TIMEOUT = 600


@dataclass(frozen=True)
class Link:
    """One process of a chain: where it dies (``kind`` None: it must complete), and what it runs.

    ``at`` places the point within the stage's events of its kind in the clean run (0 → the first,
    1 → the last), between the first commit of site ``after_site`` (when given) and the last-but-``spare``
    event: ``resolve`` turns it into the launcher's ``KIND:N@STAGE`` once the clean run is counted, so
    the ids (known at collection) say where each point is and the N follow the code's real counts."""

    kind: str | None
    stage: str = ""
    at: float = 0.0
    args: tuple[str, ...] = RUN_ARGS
    after_site: str | None = None
    spare: int = 0

    @property
    def label(self) -> str:
        verb = "rerun" if self.args[0] == "rerun" else "run"
        if self.kind is None:
            return f"{verb}-completes"
        return f"{verb}-{self.kind}@{self.stage}:{self.at:.0%}"

    def resolve(self, ref: Reference) -> str | None:
        if self.kind is None:
            return None
        count = ref.count(COUNTED[self.kind], self.stage)
        if self.kind.endswith("-swap"):  # once per run: the one replacement of the earlier output
            return f"{self.kind}:1@{self.stage}"
        assert count, f"the clean run made no {COUNTED[self.kind]} event in stage {self.stage}"
        low = ref.first(self.stage, self.after_site) if self.after_site else 1
        high = count - self.spare
        return f"{self.kind}:{low + round(self.at * (high - low))}@{self.stage}"


# --- processes ----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def env(prefect_server, tmp_path_factory) -> dict[str, str]:
    """The environment of every openmobile process: the session's Prefect server, this repo first."""
    from prefect.settings import PREFECT_API_URL

    home = tmp_path_factory.mktemp("prefect-home")
    return {**base_env(home), "PREFECT_API_URL": str(PREFECT_API_URL.value()), "PYTHONPATH": str(ROOT)}


def write_config(folder: Path, extra: dict | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    config = dict(CONFIG)
    for key, value in (extra or {}).items():
        config[key] = {**config.get(key, {}), **value}
    path = folder / "openmobile.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def cli_args(config: Path, data: Path, args: tuple[str, ...]) -> list[str]:
    return ["--config", str(config), "--data-dir", str(data), *args]


def killer_argv(point: str | None, log: Path, config: Path, data: Path, args: tuple[str, ...]) -> list[str]:
    spec = point or f"count:{log}"
    head = ["--hash-embedder"] + (["--log", str(log)] if point else [])
    return [*head, spec, "--", *cli_args(config, data, args)]


class Zygote:
    """A ``killer.py --zygote`` process: forks one fresh child per link (see its doc)."""

    def __init__(self, env: dict[str, str], cwd: Path, litellm: bool = False) -> None:
        self.cwd = cwd
        argv = [sys.executable, str(KILLER), "--zygote"] + (["--litellm"] if litellm else [])
        self.proc = subprocess.Popen(
            argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env, cwd=cwd, text=True
        )

    def run(self, argv: list[str], log: Path) -> int:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps({"argv": argv, "log": str(log), "cwd": str(self.cwd)}) + "\n")
        self.proc.stdin.flush()
        ready, _, _ = select.select([self.proc.stdout], [], [], TIMEOUT)
        if not ready:
            raise AssertionError(f"a link did not finish in {TIMEOUT}s; its output:\n{_tail(log)}")
        line = self.proc.stdout.readline()
        if not line:
            raise AssertionError(f"the zygote died (rc {self.proc.poll()}); the link's output:\n{_tail(log)}")
        return int(json.loads(line)["returncode"])

    def close(self) -> None:
        if self.proc.stdin:
            self.proc.stdin.close()
        try:
            self.proc.wait(30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(10)


def _tail(path: Path, n: int = 4000) -> str:
    return path.read_text(errors="replace")[-n:] if path.is_file() else "(no output)"


@dataclass(frozen=True)
class Played:
    """A chain's links, each with its resolved point, return code and output file; its data dir."""

    links: list[tuple[Link, str | None, int, Path]]
    data: Path


def play(zygote: Zygote, folder: Path, links: list[Link], ref: Reference) -> Played:
    """Play ``links`` on one data dir, one process each, in order (a link that does not die where it
    should is reported by the tests of the points, not here)."""
    config, data = write_config(folder), folder / "data"
    results = []
    for i, link in enumerate(links):
        point = link.resolve(ref)
        log, out = folder / f"link{i}.jsonl", folder / f"link{i}.out"
        rc = zygote.run(killer_argv(point, log, config, data, link.args), out)
        results.append((link, point, rc, out))
    return Played(results, data)


def assert_played(played: Played) -> None:
    """Every killed link died by SIGKILL at its point, every other one completed."""
    for i, (link, point, rc, out) in enumerate(played.links):
        if point is None:
            assert rc == 0, f"link {i} ({link.label}) should have completed, rc {rc}:\n{_tail(out)}"
        else:
            assert rc == -9, (
                f"link {i} ({link.label} = {point}) should have died by SIGKILL there, rc {rc} "
                f"(the point was not reached?):\n{_tail(out)}"
            )
            assert f"of stage {link.stage})" in _tail(out, 600), _tail(out)


# --- the clean reference -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Reference:
    data: Path
    events: list[dict]

    def count(self, kind: str, stage: str) -> int:
        return sum(1 for e in self.events if e["kind"] == kind and e["stage"] == stage)

    def first(self, stage: str, site: str) -> int:
        """The index in ``stage`` of its first commit made by ``site``."""
        return next(
            e["in_stage"]
            for e in self.events
            if e["kind"] == "commit" and e["stage"] == stage and e["site"] == site
        )


def reference_run(env: dict[str, str], folder: Path, extra: dict | None = None) -> Reference:
    """One uninterrupted run as a plain ``python killer.py count:…`` process (the launcher's own form)."""
    config, data, log = write_config(folder, extra), folder / "data", folder / "events.jsonl"
    done = subprocess.run(
        [sys.executable, str(KILLER), *killer_argv(None, log, config, data, RUN_ARGS)],
        env=env, cwd=folder, capture_output=True, text=True, timeout=TIMEOUT,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    events = [json.loads(line) for line in log.read_text().splitlines()]
    return Reference(data, events)


@pytest.fixture(scope="module")
def reference(env, tmp_path_factory) -> Reference:
    return reference_run(env, tmp_path_factory.mktemp("clean"))


# --- comparisons ---------------------------------------------------------------------------------------

# Report pages print when the run was created: the one value of the outputs that is a wall-clock time.
_CREATED = re.compile(rb"created \d{4}-\d\d-\d\d \d\d:\d\d:\d\d(\.\d+)?")


def output_files(data: Path) -> dict[str, bytes]:
    """Every file of the export, analysis and report folders, by path, with the data dir's own path
    (the config in the dataset card names it) and the run's creation time masked."""
    files = {}
    for folder in ("export", "analysis", "report"):
        for path in sorted((data / folder).rglob("*")):
            if path.is_file():
                raw = path.read_bytes().replace(str(data.resolve()).encode(), b"<data>")
                raw = raw.replace(str(data).encode(), b"<data>")
                files[str(path.relative_to(data))] = _CREATED.sub(b"created <time>", raw)
    return files


def leftovers(data: Path) -> list[str]:
    """Temporary files or folders a killed write left in the data dir, but a blob's temporary file:
    a blob killed mid-write leaves ``blobs/ab/.tmp-…`` that nothing reads (not a blob name, never
    served, not in the blob set compared) and nothing removes yet (docs/reliability/kill-resume.md)."""
    return sorted(
        str(p.relative_to(data))
        for p in data.rglob(".*")
        if not (p.parent.parent.name == "blobs" and p.name.startswith(".tmp-"))
    )


def paid_calls(data: Path) -> Counter:
    """llm_calls rows that hold a model's or the offline backend's answer, by (role, model)."""
    with Store(data) as store:
        rows = store.cursor().execute("SELECT role, model FROM llm_calls WHERE status = 'ok'").fetchall()
    return Counter(rows)


def assert_same(reference: Reference, data: Path) -> None:
    diff = diff_data_dirs(reference.data, data)
    assert diff.empty, str(diff)
    assert paid_calls(data) == paid_calls(reference.data)
    clean, killed = output_files(reference.data), output_files(data)
    assert sorted(killed) == sorted(clean), "export/analysis/report file names differ"
    changed = [name for name in clean if clean[name] != killed[name]]
    assert not changed, f"files with other bytes than the clean run's: {changed}"
    assert leftovers(data) == [], "a killed write left temporary files behind"


# --- the points -----------------------------------------------------------------------------------------


def chains(seed: int = SEED) -> dict[str, list[Link]]:
    """Two seeded chains that kill in every stage, in stage order (each first kill in a stage happens
    where that stage starts from scratch, so its counts are the clean run's): chain ``before`` dies
    mid-transaction, mid-blob-write, mid-export and mid-report; chain ``after`` right after commits and
    before a blob's rename, resumes once with ``rerun --failed``, completes, and is then run again
    over its finished export and report and killed while each is being replaced."""
    rng = random.Random(seed)

    def at() -> float:
        return round(rng.random(), 2)

    before = [
        Link("blob-write", "explore", at()),
        Link("before", "memory", at()),
        Link("before", "synthesize", at()),
        Link("before", "rollout", at()),
        Link("export-write", "export", at()),
        Link("before", "analyze", at()),
        Link("report-page", "report", at()),
        Link(None),
    ]
    after = [
        # Between the first explore shard marked running and the last one done: rerun --failed has work.
        Link("after", "explore", at(), after_site="runs.mark_running", spare=1),
        Link(None, args=RERUN_ARGS),
        Link("after", "memory", at()),
        Link("after", "synthesize", at()),
        Link("blob-rename", "rollout", at()),
        Link("after", "analyze", at()),
        Link(None),
        Link("export-swap", "export"),  # a run again: its export replaces the finished one
        Link("report-swap", "report"),
        Link(None),
    ]
    return {"before": before, "after": after}


CHAINS = chains()
POINTS = [(name, i) for name, links in CHAINS.items() for i, link in enumerate(links) if link.kind]


# --- the default run: two chains against the clean run ------------------------------------------------------


@pytest.fixture(scope="module")
def played(env, reference, tmp_path_factory) -> dict[str, Played]:
    """Both chains, each in its own zygote, at the same time (a core each)."""
    results: dict[str, Played] = {}
    errors: list[BaseException] = []

    def one(name: str) -> None:
        folder = tmp_path_factory.mktemp(f"chain-{name}")
        zygote = Zygote(env, folder)
        try:
            results[name] = play(zygote, folder, CHAINS[name], reference)
        except BaseException as exc:  # re-raised in the test's thread
            errors.append(exc)
        finally:
            zygote.close()

    threads = [threading.Thread(target=one, args=(name,)) for name in CHAINS]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return results


def test_the_chains_kill_at_least_ten_points_in_every_stage():
    assert len(POINTS) >= 10
    assert {CHAINS[name][i].stage for name, i in POINTS} == set(STAGES)


@pytest.mark.parametrize(("chain", "index"), POINTS, ids=[f"{n}{i}-{CHAINS[n][i].label}" for n, i in POINTS])
def test_the_process_dies_at_its_point(played, chain, index):
    link, point, rc, out = played[chain].links[index]
    assert rc == -9, f"{link.label} = {point}: rc {rc}, the point was not reached:\n{_tail(out)}"
    assert f"of stage {link.stage})" in _tail(out, 600), _tail(out)


@pytest.mark.parametrize("chain", list(CHAINS))
def test_a_chain_of_kills_ends_with_the_clean_data(played, reference, chain):
    assert_played(played[chain])
    assert_same(reference, played[chain].data)


def test_a_killed_run_leaves_its_shards_running_and_rerun_failed_takes_them(env, reference, tmp_path):
    """What a user sees after kill -9: `status` says running (the process is gone), `rerun --failed`
    re-submits those shards (they were interrupted, which is failed), and `run` continues."""
    zygote = Zygote(env, tmp_path)
    try:
        config, data = write_config(tmp_path), tmp_path / "data"
        # Right before the first memory shard's "done" commits: no memory shard is done yet.
        point = f"before:{reference.first('memory', 'runs.mark_done')}@memory"
        assert (
            zygote.run(killer_argv(point, tmp_path / "a.jsonl", config, data, RUN_ARGS), tmp_path / "a") == -9
        )
        with Store(data) as store:
            rows = store.cursor().execute("SELECT stage, status FROM shards").fetchall()
        assert {status for stage, status in rows if stage == "explore"} == {"done"}
        memory = [status for stage, status in rows if stage == "memory"]
        # The shards it had started stay "running"; one it had not started yet stays "pending". Memory
        # shards run on threads, so another shard's "done" may commit before the counted one: allowed.
        assert "running" in memory and set(memory) <= {"running", "pending", "done"}, memory
        assert (
            zygote.run(killer_argv(None, tmp_path / "b.jsonl", config, data, RERUN_ARGS), tmp_path / "b") == 0
        )
        out = " ".join((tmp_path / "b").read_text().split())
        assert f"re-submitting {memory.count('running')} failed memory shard(s)" in out, out[-2000:]
        with Store(data) as store:
            after = [
                r[0]
                for r in store.cursor().execute("SELECT status FROM shards WHERE stage = 'memory'").fetchall()
            ]
        assert (
            after.count("done") == memory.count("running") + memory.count("done") and "running" not in after
        )
    finally:
        zygote.close()


def test_an_export_sweeps_only_the_temp_folders_of_dead_processes(tmp_path):
    """The debris of a killed export (its temp folder, the earlier export it moved aside) goes at the
    next export; a live process's temp folder stays."""
    from openmobile_core.export.run import sweep_stale

    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    pid = int(dead.stdout)
    out = tmp_path / "export"
    stale = [tmp_path / f".export.tmp-{pid}-ab12", tmp_path / f".export.old-.export.tmp-{pid}-cd34"]
    live = [
        tmp_path / f".export.tmp-{os.getpid()}-ef56",
        tmp_path / ".exports.tmp-1-x",
        tmp_path / "export.tmp-1-y",
    ]
    for folder in stale + live:
        (folder / "images").mkdir(parents=True)
    sweep_stale(out)
    assert [p.exists() for p in stale] == [False, False]
    assert all(p.exists() for p in live)


# --- exhaustive: every point alone, a seeded sweep, the fake model server, the worker ----------------------


def sweep(ref: Reference, seed: int = SEED, per_stage: int = 3) -> list[str]:
    """Seeded points spread over each stage's commit counts (before and after), plus every file-write
    kind, each played alone from a fresh data dir."""
    rng = random.Random(seed + 1)
    points = []
    for stage in STAGES:
        count = ref.count("commit", stage)
        if count:
            picks = sorted(rng.sample(range(1, count + 1), min(per_stage, count)))
            points += [f"{rng.choice(['before', 'after'])}:{i}@{stage}" for i in picks]
    for kind, event, stage in (
        ("blob-write", "blob", "explore"),
        ("blob-rename", "blob", "explore"),
        ("blob-write", "blob", "rollout"),
        ("export-write", "export-file", "export"),
        ("report-page", "report-page", "report"),
    ):
        count = ref.count(event, stage)
        if count:
            points.append(f"{kind}:{rng.randint(1, count)}@{stage}")
    return points


def _sweep_points() -> list[str]:
    # The ids need the points before the reference exists: a fixed, representative list; the test
    # checks each is within the reference's counts (and `sweep()` draws the seeded one it adds).
    return [
        "before:1@explore", "after:6@explore", "blob-write:4@explore", "blob-rename:2@explore",
        "before:5@memory", "after:14@memory", "after:27@memory",
        "before:9@synthesize", "after:20@synthesize", "before:33@synthesize",
        "after:3@rollout", "before:10@rollout", "blob-write:1@rollout",
        "export-write:1@export", "export-write:4@export",
        "before:2@analyze", "after:64@analyze", "before:120@analyze",
        "report-page:1@report", "report-page:3@report",
    ]  # fmt: skip


def play_points(zygote: Zygote, folder: Path, points: list[str], ref: Reference) -> Played:
    """Play resolved points (``KIND:N@STAGE``) one after the other, then a run that completes."""
    config, data = write_config(folder), folder / "data"
    results = []
    for i, point in enumerate([*points, None]):
        log, out = folder / f"link{i}.jsonl", folder / f"link{i}.out"
        rc = zygote.run(killer_argv(point, log, config, data, RUN_ARGS), out)
        kind, stage = (point.split(":")[0], point.rsplit("@", 1)[1]) if point else (None, "")
        results.append((Link(kind, stage), point, rc, out))
    return Played(results, data)


@pytest.fixture(scope="module")
def zygote_exhaustive(env, tmp_path_factory) -> Iterator[Zygote]:
    folder = tmp_path_factory.mktemp("alone")
    zygote = Zygote(env, folder)
    yield zygote
    zygote.close()


@pytest.mark.exhaustive
@pytest.mark.parametrize("point", _sweep_points(), ids=lambda p: p.replace("@", " in "))
def test_one_kill_then_run_again_ends_with_the_clean_data(zygote_exhaustive, reference, tmp_path, point):
    kind, _, rest = point.partition(":")
    n, _, stage = rest.partition("@")
    have = reference.count(COUNTED[kind], stage)
    assert int(n) <= have, f"{point}: the clean run has {have} such events in {stage}"
    played = play_points(zygote_exhaustive, tmp_path, [point], reference)
    assert_played(played)
    assert_same(reference, played.data)


@pytest.mark.exhaustive
def test_the_seeded_sweep_of_points_each_ends_with_the_clean_data(zygote_exhaustive, reference, tmp_path):
    for i, point in enumerate(sweep(reference)):
        played = play_points(zygote_exhaustive, tmp_path / f"p{i}", [point], reference)
        assert_played(played)
        assert_same(reference, played.data)


# --- exhaustive: a model role on the fake OpenAI server, its 200 answers counted ----------------------------

ONE_APP = ("run", "--run", RUN, "--sessions", "1", "--apps", "com.arduia.expense", "--strategy", "expert")


@pytest.fixture(scope="module")
def fake_model(tmp_path_factory) -> Iterator[FakeOpenAIServer]:
    from tests.fakes.llm import elements_reply

    with FakeOpenAIServer(elements_reply) as server:
        yield server


def _annotator(server: FakeOpenAIServer) -> dict:
    # One request at a time, one app (one memory shard): at any kill at most the call being made is
    # in flight, so the count of paid calls is exact rather than bounded.
    return {"models": {"annotator": {"model": "openai/fake-vlm", "api_base": server.base_url,
                                     "max_concurrency": 1, "max_retries": 0, "timeout": 10}}}  # fmt: skip


def _answers(server: FakeOpenAIServer) -> int:
    """The server's answers to chat completions (every one a 200: no faults are configured)."""
    return sum(1 for r in server.requests if r.path.rstrip("/").endswith("chat/completions"))


@pytest.mark.exhaustive
def test_with_a_model_on_the_fake_server_no_answer_is_paid_twice(env, fake_model, tmp_path):
    """Annotator on the fake server: killed right after the first paid call's ledger row commits (and
    later in analyze), the reruns pay exactly the calls of a clean run; killed right before that row
    commits, exactly one more (the call whose answer had arrived: the one window no ledger can close)."""
    extra = _annotator(fake_model)
    zygote = Zygote(env, tmp_path, litellm=True)
    try:

        def sequence(name: str, points: list[str | None]) -> tuple[Path, int]:
            folder = tmp_path / name
            config, data = write_config(folder, extra), folder / "data"
            fake_model.reset_log()
            for i, point in enumerate(points):
                log, out = folder / f"link{i}.jsonl", folder / f"link{i}.out"
                rc = zygote.run(killer_argv(point, log, config, data, ONE_APP), out)
                assert rc == (-9 if point else 0), f"{name} link {i} ({point}): rc {rc}\n{_tail(out)}"
            return data, _answers(fake_model)

        clean, paid = sequence("clean", [None])
        events = [json.loads(line) for line in (tmp_path / "clean" / "link0.jsonl").read_text().splitlines()]
        ref = Reference(clean, events)
        records = [
            e["in_stage"] for e in events if e["stage"] == "memory" and e["site"] == "llm_calls.record"
        ]
        assert len(records) >= 2 and paid >= len(records), (records, paid)
        analyze = ref.count("commit", "analyze")

        after, paid_after = sequence(
            "after", [f"after:{records[0]}@memory", f"after:{analyze // 2}@analyze", None]
        )
        assert paid_after == paid
        assert_same(ref, after)

        before, paid_before = sequence("before", [f"before:{records[0]}@memory", None])
        assert paid_before == paid + 1
        assert_same(ref, before)
    finally:
        zygote.close()


# --- exhaustive: a Prefect worker killed mid-shard -------------------------------------------------------

POOL = "openmobile-k9"
SHARD_DEPLOYMENT = "shard/openmobile-shard-k9"


def _register_shard_deployment() -> None:
    """The pool and the ``shard`` deployment on the session's server (what ``openmobile deploy`` does)."""
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.actions import WorkPoolCreate
    from prefect.deployments.runner import EntrypointType

    from flows.shard import shard_flow

    with get_client(sync_client=True) as client:
        client.create_work_pool(WorkPoolCreate(name=POOL, type="process"), overwrite=True)
    shard_flow.to_deployment(
        "openmobile-shard-k9", work_pool_name=POOL, entrypoint_type=EntrypointType.MODULE_PATH
    ).apply()


def _worker(env: dict[str, str], root: Path, name: str) -> subprocess.Popen:
    """A ``prefect worker start --type process`` for host ``name`` (its own config, data dir and phone)
    in its own process group, so that one ``killpg`` takes its flow runs with it."""
    host = root / name
    host.mkdir(parents=True, exist_ok=True)
    config = {"data_dir": str(host / "data"), "devices": {"spec": "sim:1"}, "orchestration": {"host": name}}
    (host / "openmobile.yaml").write_text(yaml.safe_dump(config))
    worker_env = {**env, "OPENMOBILE_CONFIG": str(host / "openmobile.yaml"), "PREFECT_WORKER_QUERY_SECONDS": "1",
                  "PREFECT_WORKER_PREFETCH_SECONDS": "1", "PREFECT_RUNNER_POLL_FREQUENCY": "1"}  # fmt: skip
    prefect = str(Path(sys.executable).parent / "prefect")
    argv = [prefect, "worker", "start", "--pool", POOL, "--type", "process", "--name", name, "--limit", "1"]
    with (host / "worker.log").open("wb") as log:
        return subprocess.Popen(argv, cwd=host, env=worker_env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)  # fmt: skip


def _shard_runs(state: str | None = None) -> list[dict]:
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import (
        FlowFilter,
        FlowFilterName,
        FlowRunFilter,
        FlowRunFilterState,
        FlowRunFilterStateType,
    )

    with get_client(sync_client=True) as client:
        runs = client.read_flow_runs(
            flow_filter=FlowFilter(name=FlowFilterName(any_=["shard"])),
            flow_run_filter=FlowRunFilter(
                state=FlowRunFilterState(type=FlowRunFilterStateType(any_=[state])) if state else None
            ),
        )
    return [{"id": r.id, "name": r.name, "state": r.state_type.value if r.state_type else None} for r in runs]


def _crash(flow_run_id) -> None:
    """What the user does for a flow run whose worker died (it stays Running: nothing heartbeats for
    it): the UI's "Change state" → Crashed, the same API call."""
    from prefect.client.orchestration import get_client
    from prefect.states import Crashed

    with get_client(sync_client=True) as client:
        client.set_flow_run_state(flow_run_id, Crashed(message="its worker was killed"), force=True)


@pytest.mark.exhaustive
def test_a_worker_killed_mid_shard_then_rerun_failed_ends_with_the_clean_data(env, tmp_path):
    from tests.fakes.prefect_server import stop, wait_for

    _register_shard_deployment()
    remote = {"orchestration": {"shard_deployment": SHARD_DEPLOYMENT, "retries": 0, "retry_delay": 0}}
    workers: list[subprocess.Popen] = []

    def cli(folder: Path, args: tuple[str, ...], background: bool = False):
        config = write_config(folder, {**remote, "storage": {"shared_url": str(folder / "shared")}})
        log = folder / f"events-{len(list(folder.glob('events-*.out')))}.jsonl"
        argv = [sys.executable, str(KILLER), *killer_argv(None, log, config, folder / "data", args)]
        out = (folder / f"{log.stem}.out").open("wb")
        proc = subprocess.Popen(argv, env=env, cwd=folder, stdout=out, stderr=subprocess.STDOUT)
        if background:
            return proc
        proc.wait(TIMEOUT)
        return proc.returncode

    try:
        workers.append(_worker(env, tmp_path / "hosts", "host-0"))
        clean = tmp_path / "clean"
        assert cli(clean, RUN_ARGS) == 0, _tail(clean / "events-0.out")
        stop(workers.pop())
        events = [json.loads(line) for line in (clean / "events-0.jsonl").read_text().splitlines()]
        ref = Reference(clean / "data", events)
        done_before = {r["id"] for r in _shard_runs()}

        killed = tmp_path / "killed"
        workers.append(_worker(env, tmp_path / "hosts", "host-1"))
        parent = cli(killed, RUN_ARGS, background=True)

        def mid_shard():
            running = [r for r in _shard_runs("RUNNING") if r["id"] not in done_before]
            scratch = list((tmp_path / "hosts" / "host-1" / "data" / "scratch").glob("*/blobs/*/*.png"))
            return running[0] if running and scratch else None

        victim = wait_for(
            mid_shard, 300, "a shard flow run on host-1 that has written a screenshot", every=0.5
        )
        os.killpg(workers[0].pid, signal.SIGKILL)
        workers[0].wait(30)
        assert {r["id"]: r["state"] for r in _shard_runs()}[victim["id"]] == "RUNNING"  # nothing notices
        _crash(victim["id"])
        workers.append(_worker(env, tmp_path / "hosts", "host-2"))
        assert parent.wait(TIMEOUT) == 1, _tail(killed / "events-0.out")  # the pipeline ends Failed
        assert cli(killed, RERUN_ARGS) == 0, _tail(killed / "events-1.out")
        assert cli(killed, RUN_ARGS) == 0, _tail(killed / "events-2.out")
        diff = diff_data_dirs(ref.data, killed / "data")
        assert diff.empty, str(diff)
        assert output_files(ref.data).keys() == output_files(killed / "data").keys()
    finally:
        for w in workers:
            stop(w)
