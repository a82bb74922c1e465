"""Chat messages as frozen records, their canonical (hashable) form and their litellm wire form."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any, Literal

from openmobile_core.llm.images import png_data_url, prepare_png
from openmobile_core.ui.element import Bounds

Role = Literal["system", "user", "assistant"]


@dataclass(frozen=True, slots=True)
class TextPart:
    text: str


@dataclass(frozen=True, slots=True)
class ImagePart:
    """A PNG screenshot, optionally with an action area to box in red before it is sent.

    The box is drawn at send time, not here, so a cache hit never decodes or re-encodes an image:
    the cache key uses the source bytes' sha256 plus the box.
    """

    png: bytes
    mark: Bounds | None = None
    sha256: str = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "sha256", hashlib.sha256(self.png).hexdigest())

    def __repr__(self) -> str:
        return f"ImagePart(sha256={self.sha256[:12]}…, mark={self.mark})"


Part = TextPart | ImagePart


@dataclass(frozen=True, slots=True)
class Message:
    role: Role
    parts: tuple[Part, ...]

    @property
    def text(self) -> str:
        return "\n".join(p.text for p in self.parts if isinstance(p, TextPart))

    @property
    def images(self) -> tuple[ImagePart, ...]:
        return tuple(p for p in self.parts if isinstance(p, ImagePart))


def system(text: str) -> Message:
    return Message("system", (TextPart(text),))


def user(*parts: str | bytes | ImagePart | TextPart) -> Message:
    """A user turn from text, PNG bytes and image parts, in the order given."""
    out: list[Part] = []
    for part in parts:
        if isinstance(part, str):
            out.append(TextPart(part))
        elif isinstance(part, bytes):
            out.append(ImagePart(part))
        else:
            out.append(part)
    return Message("user", tuple(out))


def assistant(text: str) -> Message:
    return Message("assistant", (TextPart(text),))


def canonical(messages: tuple[Message, ...] | list[Message], max_image_side: int) -> list[dict[str, Any]]:
    """Messages as plain data with every image replaced by its sha256 (what the cache key hashes)."""
    out = []
    for message in messages:
        parts: list[dict[str, Any]] = []
        for part in message.parts:
            if isinstance(part, TextPart):
                parts.append({"type": "text", "text": part.text})
            else:
                parts.append(
                    {
                        "type": "image",
                        "sha256": part.sha256,
                        "mark": list(part.mark.as_tuple()) if part.mark else None,
                        "max_side": max_image_side,
                    }
                )
        out.append({"role": message.role, "content": parts})
    return out


def request_hash(
    *,
    model: str,
    api_base: str | None,
    messages: tuple[Message, ...] | list[Message],
    params: dict[str, Any],
    prompt_id: str | None,
    prompt_version: str | None,
    max_image_side: int,
) -> str:
    """sha256 of the canonical request: what, if equal, makes two calls interchangeable.

    ``api_base`` is part of it because one model name on two endpoints (say two vLLM learner
    checkpoints served as ``openai/qwen3-vl``) are different models.
    """
    payload = {
        "model": model,
        "api_base": api_base,
        "messages": canonical(messages, max_image_side),
        "params": params,
        "prompt": [prompt_id, prompt_version],
    }
    blob = json.dumps(payload, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()


def to_wire(messages: tuple[Message, ...] | list[Message], max_image_side: int) -> list[dict[str, Any]]:
    """OpenAI-style message dicts, which litellm translates for every provider."""
    out: list[dict[str, Any]] = []
    for message in messages:
        if all(isinstance(p, TextPart) for p in message.parts):
            out.append({"role": message.role, "content": message.text})
            continue
        content: list[dict[str, Any]] = []
        for part in message.parts:
            if isinstance(part, TextPart):
                content.append({"type": "text", "text": part.text})
            else:
                png = prepare_png(part.png, max_image_side, part.mark)
                content.append({"type": "image_url", "image_url": {"url": png_data_url(png)}})
        out.append({"role": message.role, "content": content})
    return out
