"""Embeddings: the packaged MiniLM offline (384 dims, unit length, meaningful), batching, hooks."""

from __future__ import annotations

import numpy as np
import pytest

from openmobile_core.errors import ConfigError
from openmobile_core.memory import embed as E


@pytest.fixture(scope="module")
def minilm() -> E.SentenceTransformerEmbedder:
    return E.SentenceTransformerEmbedder(batch_size=8)


def test_minilm_vectors_are_384_dim_unit_length(minilm):
    vectors = minilm.embed(["Turn on Wi-Fi", "Open the alarm list", "Delete this contact"])
    assert vectors.shape == (3, 384) and vectors.dtype == np.float32
    assert np.allclose(np.linalg.norm(vectors, axis=1), 1.0, atol=1e-5)
    assert minilm.dim == 384 and minilm.model_name == "all-MiniLM-L6-v2"


def test_similar_sentences_are_closer(minilm):
    a, b, c = minilm.embed(
        ["Turn on Wi-Fi", "Enable the wireless network connection", "Delete the contact named Alice"]
    )
    assert float(a @ b) > float(a @ c) + 0.2


def test_model_loads_once_per_process(minilm):
    minilm.embed(["warm up"])
    loads = E.LOAD_COUNT["n"]
    other = E.SentenceTransformerEmbedder("sentence-transformers/all-MiniLM-L6-v2", batch_size=2)
    assert other.model is minilm.model
    other.embed(["again"])
    assert E.LOAD_COUNT["n"] == loads


def test_duplicates_embedded_once_and_order_kept(minilm):
    texts = ["Set an alarm", "Rename the file", "Set an alarm"]
    vectors = minilm.embed(texts)
    assert np.array_equal(vectors[0], vectors[2])
    assert np.allclose(vectors[1], minilm.embed(["Rename the file"])[0], atol=1e-6)
    assert minilm.embed([]).shape == (0, 384)


def test_callable_embedder_batches_and_normalises():
    calls: list[list[str]] = []

    def fake(texts: list[str]) -> list[list[float]]:
        calls.append(texts)
        return [[float(len(t)), 1.0, 0.0] for t in texts]

    emb = E.make_embedder("litellm:openai/text-embedding-3-small", batch_size=2, litellm_embed=fake)
    vectors = emb.embed(["a", "bb", "ccc", "a", "dddd"])
    assert [len(c) for c in calls] == [2, 2]  # 4 distinct texts in batches of 2
    assert vectors.shape == (5, 3) and np.allclose(np.linalg.norm(vectors, axis=1), 1.0)
    assert np.array_equal(vectors[0], vectors[3])
    assert emb.model_name == "litellm:openai/text-embedding-3-small" and emb.dim == 3


def test_callable_embedder_rejects_bad_replies():
    emb = E.CallableEmbedder("m", lambda texts: [[1.0, 2.0]])
    with pytest.raises(E.EmbeddingError, match="expected 2 vectors"):
        emb.embed(["a", "b"])
    emb = E.CallableEmbedder("m", lambda texts: [[float("nan")] for _ in texts])
    with pytest.raises(E.EmbeddingError, match="non-finite"):
        emb.embed(["a"])


def test_litellm_model_without_a_hook_is_a_config_error():
    with pytest.raises(ConfigError, match="litellm_embed"):
        E.make_embedder("litellm:openai/text-embedding-3-large")


def test_unknown_model_fails_offline_with_a_clear_error(tmp_path):
    emb = E.SentenceTransformerEmbedder(str(tmp_path / "no-such-model"))
    with pytest.raises(E.EmbeddingError, match="cannot load"):
        emb.embed(["x"])
