"""Embeddings through litellm's real HTTP path against the fake server, as a memory embedder."""

from __future__ import annotations

import numpy as np
import pytest

from openmobile_core.config import Settings
from openmobile_core.errors import ModelRequestError
from openmobile_core.llm.embeddings import litellm_embed_fn
from openmobile_core.llm.keys import ApiKey
from openmobile_core.memory.embed import make_embedder
from tasks.runtime import close_all, embedder_for
from tests.fakes.openai_server import FakeOpenAIServer


def test_litellm_embedder_returns_unit_vectors_in_input_order():
    with FakeOpenAIServer() as server:
        fn = litellm_embed_fn(
            "openai/fake-embed", api_base=server.base_url, api_key=ApiKey("K", "sk-test-1234")
        )
        embedder = make_embedder("litellm:openai/fake-embed", batch_size=2, litellm_embed=fn)
        vectors = embedder.embed(["Open Wi-Fi settings", "Delete the alarm", "Open Wi-Fi settings"])
        assert vectors.shape == (3, 16)
        assert np.allclose(np.linalg.norm(vectors, axis=1), 1.0, atol=1e-5)
        assert np.allclose(vectors[0], vectors[2]) and not np.allclose(vectors[0], vectors[1])
        assert any(r.path.endswith("/embeddings") for r in server.requests)
        assert all(r.header("Authorization") == "Bearer sk-test-1234" for r in server.requests)


def test_embedding_failure_is_typed_and_transient_on_connection_loss():
    fn = litellm_embed_fn("openai/fake-embed", api_base="http://127.0.0.1:9/v1", timeout=2)
    with pytest.raises(ModelRequestError) as info:
        fn(["x"])
    assert info.value.transient


def test_settings_choose_the_litellm_embedder(tmp_path, monkeypatch):
    monkeypatch.setenv("EMBED_KEY", "sk-embed-5678")
    with FakeOpenAIServer() as server:
        settings = Settings.model_validate(
            {
                "data_dir": str(tmp_path),
                "memory": {
                    "embedding_model": "litellm:openai/fake-embed",
                    "embedding_api_base": server.base_url,
                    "embedding_api_key_env": "EMBED_KEY",
                },
            }
        )
        try:
            embedder = embedder_for(settings)
            assert embedder.model_name == "litellm:openai/fake-embed"
            assert embedder.embed(["hello"]).shape == (1, 16)
            (request,) = [r for r in server.requests if r.path.endswith("/embeddings")]
            assert request.header("Authorization") == "Bearer sk-embed-5678"  # the key from the env var
        finally:
            close_all()


def test_retry_backoff_comes_from_the_config(tmp_path):
    from tasks.runtime import client_for

    settings = Settings.model_validate(
        {"data_dir": str(tmp_path), "models": {"retry": {"base_delay": 0.25, "max_delay": 3}}}
    )
    try:
        policy = client_for(settings)._caller.retry
        assert (policy.base_delay, policy.max_delay) == (0.25, 3.0)
    finally:
        close_all()
