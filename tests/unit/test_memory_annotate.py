"""Annotation end to end through litellm's real HTTP path (the fake server): what the annotator is
shown, provenance on every row, re-annotation when the producer changes, failures typed and retried
only when worth it."""

from __future__ import annotations

import json

import pytest

from openmobile_core.config import MemoryConfig, ModelsConfig
from openmobile_core.errors import ModelError
from openmobile_core.llm import ModelClient
from openmobile_core.llm.images import png_data_url, prepare_png
from openmobile_core.llm.prompts.functionality_extraction import USER, USER_NO_BEFORE
from openmobile_core.memory.annotate import annotate_app, annotation_input, entry_transition
from openmobile_core.memory.build import dedup_app
from openmobile_core.memory.embed import CallableEmbedder
from openmobile_core.memory.stage import build_app_memory
from openmobile_core.store import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.store.llm_calls import LlmCallRepo
from openmobile_core.store.memory import MemoryRepo
from openmobile_core.ui.element import Bounds
from tests.fakes.llm import FAST_RETRY, elements_reply, fake_models
from tests.fakes.openai_server import FakeOpenAIServer, RecordedRequest, Reply
from tests.fakes.rows import observation_row, transition_row
from tests.fakes.screens import pattern_png

pytestmark = pytest.mark.network

APP = "com.example.contacts"
LABEL = "Contacts"
RUN = "r1"
ROW = Bounds(0, 120, 216, 200)  # the list row the explorer tapped


def _node(bounds: str, **attrs: str) -> str:
    defaults = {"text": "", "resource-id": "", "class": "android.widget.TextView", "package": APP}
    defaults.update({("class" if k == "class_" else k.replace("_", "-")): v for k, v in attrs.items()})
    defaults.setdefault("enabled", "true")
    for flag in ("clickable", "long-clickable", "scrollable", "checkable", "checked", "focusable"):
        defaults.setdefault(flag, "false")
    body = " ".join(f'{k}="{v}"' for k, v in defaults.items())
    return f'<node {body} bounds="{bounds}" />'


def _screen_xml(*nodes: str) -> str:
    return '<hierarchy rotation="0">' + "".join(nodes) + "</hierarchy>"


# The contact list (titled like the app) and a contact's page with no toolbar title: its first text
# is a phone number, which the offline annotator must never take as the list's name.
LIST_XML = _screen_xml(
    _node("[0,0][216,60]", text="Contacts", resource_id=f"{APP}:id/title"),
    _node("[0,120][216,200]", text="Alice Smith", clickable="true", class_="android.widget.Button"),
    _node("[0,200][216,280]", text="(773) 772-0692"),
)
DETAIL_XML = _screen_xml(
    _node("[0,60][216,120]", text="(773) 772-0692"),
    _node("[0,120][216,200]", text="Call", clickable="true", class_="android.widget.Button"),
)
EDIT_XML = _screen_xml(
    _node("[0,0][216,60]", text="Edit contact", resource_id=f"{APP}:id/title"),
    _node("[0,120][216,200]", text="Save", clickable="true", class_="android.widget.Button"),
)
SCREENS = {"list": (5, LIST_XML), "detail": (9, DETAIL_XML), "edit": (22, EDIT_XML)}
# session → [(screen, action that led here, changed)]. Session 0: the list at launch, a contact,
# back to the list. Session 1: a contact at launch, the edit form reached by an action recorded as
# changing nothing (a dead tap that landed on a redraw), then a scroll that changed nothing.
SESSIONS = [
    [("list", None, None), ("detail", "click", True), ("list", "back", True)],
    [("detail", None, None), ("edit", "click", False), ("edit", "scroll_up", False)],
]


def _write(store: Store) -> dict[str, str]:
    """Observations, sessions, transitions; returns screen name → its first observation id."""
    first: dict[str, str] = {}
    for index, steps in enumerate(SESSIONS):
        sid = stable_id("sess", RUN, APP, index)
        obs, trs = [], []
        for step, (name, action, changed) in enumerate(steps):
            pattern, xml = SCREENS[name]
            oid = stable_id("obs", sid, step)
            first.setdefault(name, oid)
            sha = store.blobs.put(pattern_png(pattern))
            obs.append(observation_row(RUN, sid, APP, step, sha, hierarchy=xml, package=APP))
            if action is not None:
                bounds = ROW.to_string() if action == "click" else None
                extra = dict(action=json.dumps({"type": action}), target_bounds=bounds, changed=changed)
                trs.append(transition_row(RUN, sid, APP, step, action, **extra))
        with store.transaction() as cur:
            store.upsert("observations", obs, cur=cur)
            store.upsert("transitions", trs, cur=cur)
            store.upsert(
                "sessions", [{"id": sid, "run_id": RUN, "app": APP, "session_index": index}], cur=cur
            )
    dedup_app(store, RUN, APP, MemoryConfig())
    return first


def _screens(store: Store) -> dict[str, str]:
    """screen name → screen id, by the representative's screenshot."""
    by_sha = {s.screenshot_sha: s.id for s in MemoryRepo(store).screens(RUN, APP)}
    return {name: by_sha[store.blobs.put(pattern_png(pattern))] for name, (pattern, _xml) in SCREENS.items()}


def _model_client(server: FakeOpenAIServer, store: Store, **overrides: object) -> ModelClient:
    models = fake_models(server.base_url, roles=("annotator",), **overrides)
    return ModelClient(models, store=store, run_id=RUN, retry=FAST_RETRY)


def _offline_client(store: Store) -> ModelClient:
    return ModelClient(ModelsConfig(), store=store, run_id=RUN)


def _is_list(request: RecordedRequest) -> bool:
    return request.images() == [png_data_url(pattern_png(SCREENS["list"][0]))]


def test_the_entry_transition_is_the_shown_screenshots_and_changed_something(data_dir):
    with Store(data_dir) as store:
        first = _write(store)
        repo = MemoryRepo(store)
        ids = _screens(store)
        list_screen, detail, edit = (repo.screen(ids[n]) for n in ("list", "detail", "edit"))
        # The list shown is the one launched: the back into its other member is not its entry.
        assert entry_transition(repo, list_screen) is None
        entry = entry_transition(repo, detail)
        assert entry is not None and entry.to_observation_id == detail.representative_observation_id
        assert entry.action_type == "click" and entry.from_observation_id == first["list"]
        # The only actions into the edit form changed nothing: no predecessor, not a wrong one.
        assert entry_transition(repo, edit) is None
        shown = annotation_input(store, repo, list_screen, LABEL)
        assert shown.before_png is None and shown.action_type == "launch"
        # The offline annotator's breadcrumb is the screen's own title, not the phone number of
        # the contact page the explorer came back from.
        assert shown.breadcrumb == "Contacts"
        assert annotation_input(store, repo, detail, LABEL).breadcrumb == "(773) 772-0692"


def test_offline_descriptions_name_the_list_by_its_own_title(data_dir):
    with Store(data_dir) as store:
        _write(store)
        ids = _screens(store)
        outcome = annotate_app(store, _offline_client(store), RUN, APP, LABEL)
        assert outcome.annotated == 3 and not outcome.failed
        funcs = [f for f in MemoryRepo(store).functionalities(RUN, APP) if f.screen_id == ids["list"]]
        assert funcs and all("on the Contacts screen" in f.description for f in funcs)
        assert not any("on the (773) 772-0692 screen" in f.description for f in funcs)


def test_requests_show_the_screenshot_its_entry_and_the_prompt(data_dir):
    with Store(data_dir) as store, FakeOpenAIServer(elements_reply) as server:
        _write(store)
        repo = MemoryRepo(store)
        ids = _screens(store)
        outcome = annotate_app(store, _model_client(server, store), RUN, APP, LABEL)
        assert (outcome.annotated, outcome.failed, outcome.already_done) == (3, (), 0)
        assert len(server.requests) == 3
        by_images = {len(r.images()): r for r in server.requests if not _is_list(r)}
        list_request = next(r for r in server.requests if _is_list(r))
        # The launched list: one image (itself), the no-predecessor prompt.
        assert USER_NO_BEFORE.format(app_name=LABEL, action_type="launch") in list_request.text()
        # The contact page: the list with the tapped row boxed in red, then the page itself.
        detail = by_images[2]
        list_png, detail_png = pattern_png(SCREENS["list"][0]), pattern_png(SCREENS["detail"][0])
        assert detail.images() == [
            png_data_url(prepare_png(list_png, 1280, ROW)),
            png_data_url(detail_png),
        ]
        assert USER.format(app_name=LABEL, action_type="click") in detail.text()
        # The edit form, entered only by a no-op: shown alone.
        assert by_images[1].images() == [png_data_url(pattern_png(SCREENS["edit"][0]))]
        assert "There is no Screen Before" in by_images[1].text()
        funcs = repo.functionalities(RUN, APP)
        assert {f.screen_id for f in funcs} == set(ids.values())
        assert {(f.label, f.type) for f in funcs} == {("Wi-Fi", "functionality"), ("Home network", "data")}


def test_a_failed_screen_is_recorded_and_only_it_is_retried(data_dir):
    def responder(request: RecordedRequest) -> Reply | str:
        if len(request.images()) == 2:  # the contact page's request
            return Reply(status=400, body=json.dumps({"error": {"message": "image too large", "code": 400}}))
        return elements_reply(request)

    with Store(data_dir) as store, FakeOpenAIServer(responder) as server:
        _write(store)
        repo = MemoryRepo(store)
        ids = _screens(store)
        outcome = annotate_app(store, _model_client(server, store), RUN, APP, LABEL)
        assert outcome.annotated == 2 and [f.screen_id for f in outcome.failed] == [ids["detail"]]
        assert not outcome.failed[0].transient  # a 4xx: retrying the same request cannot help
        assert len(server.requests) == 3  # and it was sent once, not retried
        failed = repo.screen(ids["detail"])
        assert failed.annotation_status == "failed" and failed.annotation_error_transient is False
        assert "ModelClientError" in failed.annotation_error and "image too large" in failed.annotation_error
        assert [c.status for c in LlmCallRepo(store).calls() if c.status != "ok"] == ["error"]

        server.responder = elements_reply
        server.reset_log()
        again = annotate_app(store, _model_client(server, store), RUN, APP, LABEL)
        assert (again.annotated, again.failed, again.already_done) == (1, (), 2)
        assert len(server.requests) == 1 and len(server.requests[0].images()) == 2
        assert repo.screen(ids["detail"]).annotation_status == "done"


def _embedder() -> CallableEmbedder:
    import numpy as np

    def embed(texts: list[str]) -> np.ndarray:
        return np.asarray([[len(t) % 7 + 1.0, len(t) % 5 + 1.0, 1.0] for t in texts], dtype=np.float32)

    return CallableEmbedder("toy", embed)


def _shard(store: Store, client: ModelClient, **kwargs: object):
    return build_app_memory(
        store,
        client,
        _embedder(),
        run_id=RUN,
        app=APP,
        config=MemoryConfig(),
        app_labels={APP: LABEL},
        **kwargs,
    )


@pytest.mark.parametrize(
    ("reply", "kind", "transient", "requests_per_screen"),
    [
        (
            Reply(status=400, body='{"error": {"message": "bad request", "code": 400}}'),
            "ModelClientError",
            False,
            1,
        ),
        (
            Reply(status=401, body='{"error": {"message": "bad key", "code": 401}}'),
            "ModelClientError",
            False,
            1,
        ),
        ("I looked at the screen and it is fine.", "ModelOutputError", False, 3),  # 1 ask + 2 re-asks
        (Reply(status=500, body='{"error": {"message": "boom", "code": 500}}'), "ModelServerError", True, 3),
        (
            Reply(status=429, body='{"error": {"message": "slow down", "code": 429}}'),
            "ModelRateLimitError",
            True,
            3,
        ),
    ],
)
def test_failures_keep_the_model_layers_kind(data_dir, reply, kind, transient, requests_per_screen):
    with Store(data_dir) as store, FakeOpenAIServer(lambda request: reply) as server:
        _write(store)
        client = _model_client(server, store, max_retries=2)
        with pytest.raises(ModelError) as info:
            _shard(store, client)
        assert info.value.transient is transient
        assert f"3 screen(s) of {APP} could not be annotated" in str(info.value)
        assert len(server.requests) == 3 * requests_per_screen
        screens = MemoryRepo(store).screens(RUN, APP)
        assert all(s.annotation_status == "failed" and kind in s.annotation_error for s in screens)
        assert all(s.annotation_error_transient is transient for s in screens)

        # An automatic retry (retry_permanent=False) leaves permanent failures alone: nothing is paid.
        server.reset_log()
        with pytest.raises(ModelError):
            _shard(store, client, retry_permanent=False)
        assert len(server.requests) == (3 * requests_per_screen if transient else 0)


def test_mixed_failures_make_the_shard_transient_and_a_retry_skips_the_permanent(data_dir):
    def responder(request: RecordedRequest) -> Reply | str:
        if _is_list(request):
            return Reply(status=503, body='{"error": {"message": "overloaded", "code": 503}}')
        if len(request.images()) == 2:
            return Reply(status=400, body='{"error": {"message": "bad image", "code": 400}}')
        return elements_reply(request)

    with Store(data_dir) as store, FakeOpenAIServer(responder) as server:
        _write(store)
        client = _model_client(server, store, max_retries=1)
        with pytest.raises(ModelError) as info:
            _shard(store, client)
        assert info.value.transient and "1 of them transiently" in str(info.value)
        server.responder = elements_reply
        server.reset_log()
        result = None
        with pytest.raises(ModelError) as info:  # the 400 screen still counts as failed
            result = _shard(store, client, retry_permanent=False)
        assert result is None and not info.value.transient
        assert len(server.requests) == 1 and _is_list(server.requests[0])  # only the transient one


def test_provenance_and_reannotation_when_the_annotator_changes(data_dir):
    with Store(data_dir) as store, FakeOpenAIServer(elements_reply) as server:
        _write(store)
        repo = MemoryRepo(store)
        first = _shard(store, _offline_client(store))
        assert first.annotated == 3 and first.reannotated == 0
        assert {f.screen_id for f in repo.functionalities(RUN, APP)} == set(_screens(store).values())
        offline = repo.functionalities(RUN, APP)
        calls = {c.model: c for c in LlmCallRepo(store).calls()}
        assert offline and all(f.producer is not None and f.producer.is_offline for f in offline)
        assert {f.producer.model for f in offline} == {"offline:tree-annotator"}
        assert {(f.producer.prompt_id, f.producer.prompt_version) for f in offline} == {
            ("functionality_extraction", "1")
        }
        assert all(s.annotation_producer.backend == "offline" for s in repo.screens(RUN, APP))
        assert "offline:tree-annotator" in calls
        offline_call_ids = {f.producer.call_id for f in offline}
        assert None not in offline_call_ids and len(offline_call_ids) == 3  # one call per screen

        # The same (offline) producer again: nothing to do.
        again = annotate_app(store, _offline_client(store), RUN, APP, LABEL)
        assert (again.annotated, again.already_done) == (0, 3)

        # A model configured now: every screen is re-annotated by it, no --reannotate needed.
        model = _shard(store, _model_client(server, store))
        assert (model.annotated, model.reannotated) == (3, 3) and len(server.requests) == 3
        funcs = repo.functionalities(RUN, APP)
        assert {(f.producer.backend, f.producer.model) for f in funcs} == {("model", "openai/gpt-4o-mini")}
        ledger = {c.request_hash: c for c in LlmCallRepo(store).calls() if c.model == "openai/gpt-4o-mini"}
        ids = {f.producer.call_id for f in funcs}
        assert len(ids) == 3 and ids == {stable_id("llm", h, RUN) for h in ledger}
        assert {f.label for f in funcs} == {"Wi-Fi", "Home network"}  # the offline rows are gone
        assert model.embedded == len(funcs)  # new texts, new vectors

        # Same model again: no request; forced: asked again past the cache.
        server.reset_log()
        assert annotate_app(store, _model_client(server, store), RUN, APP, LABEL).already_done == 3
        assert server.requests == []
        forced = annotate_app(store, _model_client(server, store), RUN, APP, LABEL, reannotate=True)
        assert forced.annotated == 3 and len(server.requests) == 3
