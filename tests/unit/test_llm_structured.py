"""JSON extraction and validation of model replies, retry timing rules, and the canonical request hash."""

from __future__ import annotations

import email.utils
import io
import random

import pytest
from PIL import Image

from openmobile_core.llm.messages import ImagePart, canonical, request_hash, system, to_wire, user
from openmobile_core.llm.prompts.task_scoring import ScoresOut
from openmobile_core.llm.retry import RetryPolicy, parse_retry_after
from openmobile_core.llm.structured import OutputInvalid, extract_json, parse_reply, reask_message
from openmobile_core.ui.element import Bounds


def _png(w: int = 40, h: int = 80, color: tuple[int, int, int] = (0, 120, 255)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (w, h), color).save(buf, format="PNG")
    return buf.getvalue()


@pytest.mark.parametrize(
    "text, expected",
    [
        ('{"a": 1}', {"a": 1}),
        ('```json\n[{"a": 1}]\n```', [{"a": 1}]),
        ('Here you go:\n```\n{"a": [1, 2]}\n```\nHope it helps', {"a": [1, 2]}),
        ('Sure. The answer is {"a": "x [y] {z}"} — done.', {"a": "x [y] {z}"}),
        ("{'a': 1, 'b': [1, 2,],}", {"a": 1, "b": [1, 2]}),  # repaired: quotes, trailing commas
        (
            'See [note] first. [{"type": "data", "label": "x", "description": "y"}]',
            [{"type": "data", "label": "x", "description": "y"}],
        ),
        ("[]", []),
    ],
)
def test_extract_json_tolerates_fences_prose_and_slips(text, expected):
    assert extract_json(text) == expected


@pytest.mark.parametrize(
    "text, problem",
    [
        ('[{"type": "functionality", "label": "Wi', "cut off"),
        ('{"complexity": 4, "clarity": 5, "reasonab', "cut off"),
        ("Sure! Everything looks fine to me.", "no JSON"),
        ("", "empty"),
        (None, "empty"),
    ],
)
def test_extract_json_rejects_truncated_and_prose(text, problem):
    with pytest.raises(OutputInvalid, match=problem):
        extract_json(text)


def test_validation_error_names_the_field_for_the_reask():
    with pytest.raises(OutputInvalid) as info:
        parse_reply(ScoresOut, '{"complexity": 9, "clarity": 4}')
    message = str(info.value)
    assert "complexity" in message and "reasonableness" in message
    reask = reask_message(message)
    assert reask.role == "user" and "complexity" in reask.text and "JSON" in reask.text


def test_retry_after_forms():
    assert parse_retry_after({"Retry-After": "2"}) == 2.0
    assert parse_retry_after({"retry-after-ms": "250", "Retry-After": "9"}) == 0.25
    when = email.utils.formatdate(1_000_030, usegmt=True)
    assert parse_retry_after({"Retry-After": when}, now=1_000_000) == pytest.approx(30, abs=1)
    assert parse_retry_after({"Retry-After": "soon"}) is None
    assert parse_retry_after({}) is None


def test_backoff_grows_is_capped_and_honours_retry_after():
    policy = RetryPolicy(base_delay=1.0, max_delay=8.0, jitter=0.5, max_retry_after=30)
    rng = random.Random(1)
    delays = [policy.delay(n, None, rng) for n in range(1, 8)]
    assert all(0.5 * min(8, 2 ** (n - 1)) <= d <= min(8, 2 ** (n - 1)) for n, d in enumerate(delays, 1))
    assert max(delays) <= 8.0
    assert 3.0 <= policy.delay(1, 3.0, rng) <= 3.3  # the server's number, plus a little jitter
    assert policy.delay(1, 3600, rng) <= 33  # capped


def test_request_hash_uses_image_hash_and_output_params():
    a, b = _png(color=(1, 2, 3)), _png(color=(3, 2, 1))
    msgs = [system("s"), user(ImagePart(a), "hello")]
    base = dict(
        model="m",
        api_base=None,
        params={"temperature": 0.0},
        prompt_id="p",
        prompt_version="1",
        max_image_side=64,
    )
    h = request_hash(messages=msgs, **base)
    assert h == request_hash(messages=[system("s"), user(ImagePart(a), "hello")], **base)
    assert h != request_hash(messages=[system("s"), user(ImagePart(b), "hello")], **base)
    assert h != request_hash(
        messages=[system("s"), user(ImagePart(a, mark=Bounds(0, 0, 5, 5)), "hello")], **base
    )
    assert h != request_hash(messages=msgs, **{**base, "prompt_version": "2"})
    assert h != request_hash(messages=msgs, **{**base, "params": {"temperature": 0.7}})
    assert h != request_hash(messages=msgs, **{**base, "api_base": "http://other/v1"})
    flat = str(canonical(msgs, 64))
    assert ImagePart(a).sha256 in flat and "base64" not in flat


def test_wire_form_downscales_images_to_the_max_side():
    big = _png(400, 800)
    wire = to_wire([user(ImagePart(big, mark=Bounds(10, 10, 100, 100)), "hi")], max_image_side=200)
    part = wire[0]["content"][0]
    assert part["type"] == "image_url" and part["image_url"]["url"].startswith("data:image/png;base64,")
    import base64

    png = base64.b64decode(part["image_url"]["url"].split(",", 1)[1])
    assert Image.open(io.BytesIO(png)).size == (100, 200)
    assert to_wire([system("x")], 200) == [{"role": "system", "content": "x"}]
