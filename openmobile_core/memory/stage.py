"""One app's memory, end to end: dedup → annotate → embed → index (what a memory shard runs)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from openmobile_core.config import MemoryConfig
from openmobile_core.errors import ModelError, StoreError
from openmobile_core.llm.client import ModelClient
from openmobile_core.memory.annotate import AnnotationFailure, annotate_app
from openmobile_core.memory.build import ALL_APPS, dedup_app, embed_functionalities, ensure_app_index
from openmobile_core.memory.embed import Embedder
from openmobile_core.memory.retrieval import Retriever, ScreenContext, load_app_memory
from openmobile_core.store.db import Store
from openmobile_core.store.memory import MemoryRepo


@dataclass(frozen=True, slots=True)
class AppMemoryResult:
    app: str
    observations: int
    screens: int
    true_states: int
    purity: float | None
    ari: float | None
    annotated: int
    reannotated: int  # of ``annotated``: screens whose earlier annotation (another producer) was replaced
    annotation_failed: int
    functionalities: int
    embedded: int
    index_built: bool

    def as_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def build_app_memory(
    store: Store,
    client: ModelClient,
    embedder: Embedder,
    *,
    run_id: str,
    app: str,
    config: MemoryConfig,
    app_labels: Mapping[str, str],
    reannotate: bool = False,
    retry_permanent: bool = True,
) -> AppMemoryResult:
    """One shard of the memory stage. ``app`` is a package (per-app dedup, the default) or ``ALL_APPS``
    (``memory.per_app: false``: one global dedup over the run, then every app's annotation, embeddings
    and index). ``app_labels`` (package → the name a user sees, from the device pool or the config)
    names the app in the annotator's context; a package without a label is named by itself.

    Every step is idempotent; a screen whose annotation failed fails the shard after the others are
    done, so the shard shows as failed and a rerun retries just those screens. The shard's error is
    transient only when some screen failed transiently (rate limit, timeout, 5xx): a rejected
    request or a reply that never validated is not retried automatically."""
    dedup = dedup_app(store, run_id, None if app == ALL_APPS else app, config)
    repo = MemoryRepo(store)
    apps = sorted({c.app for c in dedup.clusters}) if app == ALL_APPS else [app]
    annotated = reannotated = embedded = 0
    failed: list[AnnotationFailure] = []
    built = False
    for one in apps:
        annotation = annotate_app(
            store,
            client,
            run_id,
            one,
            app_labels.get(one, one),
            reannotate=reannotate,
            retry_permanent=retry_permanent,
        )
        annotated += annotation.annotated
        reannotated += annotation.replaced
        failed += annotation.failed
        embedded += embed_functionalities(store, run_id, one, embedder)
        built = ensure_app_index(store, run_id, one, embedder.model_name)[1] or built
    if failed:
        transient = [f for f in failed if f.transient]
        first = (transient or failed)[0]
        raise ModelError(
            f"{len(failed)} screen(s) of {app} could not be annotated, {len(transient)} of them transiently "
            f"(first: {first.screen_id}: {first.error})",
            transient=bool(transient),
        )
    q = dedup.quality
    return AppMemoryResult(
        app=app,
        observations=dedup.observations,
        screens=len(dedup.clusters),
        true_states=q.true_states,
        purity=q.purity,
        ari=q.ari,
        annotated=annotated,
        reannotated=reannotated,
        annotation_failed=len(failed),
        functionalities=sum(len(repo.functionalities(run_id, one)) for one in apps),
        embedded=embedded,
        index_built=built,
    )


def screen_context(store: Store, screen_id: str, config: MemoryConfig) -> ScreenContext:
    """The full synthesis context of one unique screen: itself, short-term and long-term memory."""
    screen = MemoryRepo(store).screen(screen_id)
    if screen is None:
        raise StoreError(f"no screen {screen_id!r} in {store.path}")
    memory = load_app_memory(store, screen.run_id, screen.app, config.embedding_model)
    index, _ = ensure_app_index(store, screen.run_id, screen.app, config.embedding_model)
    return Retriever.from_config(memory, config, index).context(screen_id)
