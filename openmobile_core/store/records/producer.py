"""Who produced a row of model output: backend, model, prompt and the ``llm_calls`` row, as one record.

Every stage that stores model output stores a ``Producer`` with it, so offline output is never
presented as a model's, and a stage can tell whether a stored result came from what is configured
now (``same_source``) and redo it when not.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Backend = Literal["offline", "model"]


@dataclass(frozen=True, slots=True)
class Producer:
    """``model`` is the litellm model name, or the offline implementation's name (``offline:…``)."""

    backend: Backend
    model: str
    prompt_id: str
    prompt_version: str
    call_id: str | None = None  # the llm_calls row that answered (None: no ledger was kept)

    @property
    def is_offline(self) -> bool:
        return self.backend == "offline"

    def source(self) -> tuple[str, str, str, str]:
        """What defines the output apart from the individual call: backend, model, prompt, version."""
        return (self.backend, self.model, self.prompt_id, self.prompt_version)

    def same_source(self, other: Producer | None) -> bool:
        return other is not None and self.source() == other.source()

    def describe(self) -> str:
        return f"{self.model} ({self.prompt_id} v{self.prompt_version})"

    @classmethod
    def from_columns(
        cls,
        backend: str | None,
        model: str | None,
        prompt_id: str | None,
        prompt_version: str | None,
        call_id: str | None,
    ) -> Producer | None:
        """From the ``producer_*`` columns; None for rows written before producers were stored."""
        if backend is None or model is None:
            return None
        return cls(backend, model, prompt_id or "", prompt_version or "", call_id)  # type: ignore[arg-type]

    def columns(self) -> dict[str, str | None]:
        return {
            "producer_backend": self.backend,
            "producer_model": self.model,
            "producer_prompt_id": self.prompt_id,
            "producer_prompt_version": self.prompt_version,
            "producer_call_id": self.call_id,
        }


PRODUCER_COLUMNS = (
    "producer_backend",
    "producer_model",
    "producer_prompt_id",
    "producer_prompt_version",
    "producer_call_id",
)
