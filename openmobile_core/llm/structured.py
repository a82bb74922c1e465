"""Structured replies: find the JSON in a model's text, validate it with pydantic, phrase a re-ask."""

from __future__ import annotations

import json
from typing import Any, TypeVar

import json_repair
from pydantic import BaseModel, ValidationError

from openmobile_core.llm.messages import Message, user

M = TypeVar("M", bound=BaseModel)


class OutputInvalid(Exception):
    """A reply that cannot be used; the message is written to be shown to the model in a re-ask."""


def _spans(text: str) -> tuple[list[tuple[int, int]], bool]:
    """Top-level ``{…}``/``[…]`` candidates as (start, end), and whether one never closes.

    String-aware, so brackets inside JSON strings don't count. Scanning stops at a bracket that
    never closes: whatever follows it is a fragment of that cut-off value, not a candidate.
    """
    spans: list[tuple[int, int]] = []
    i, n = 0, len(text)
    while i < n:
        if text[i] not in "[{":
            i += 1
            continue
        depth, in_string, escaped, j = 0, False, False, i
        end = None
        while j < n:
            c = text[j]
            if in_string:
                if escaped:
                    escaped = False
                elif c == "\\":
                    escaped = True
                elif c == '"':
                    in_string = False
            elif c == '"':
                in_string = True
            elif c in "[{":
                depth += 1
            elif c in "]}":
                depth -= 1
                if depth == 0:
                    end = j + 1
                    break
            j += 1
        if end is None:
            return spans, True
        spans.append((i, end))
        i = end
    return spans, False


def _strip_fences(text: str) -> list[str]:
    """Contents of ```json … ``` (or bare ```) fences, if any, else the whole text."""
    if "```" not in text:
        return [text]
    pieces = text.split("```")
    fenced = []
    for k in range(1, len(pieces), 2):
        body = pieces[k]
        first_line, _, rest = body.partition("\n")
        if first_line.strip().isalpha() or not first_line.strip():
            body = rest  # drop the language tag (json, JSON, …)
        fenced.append(body)
    return fenced + [text]


def extract_json(text: str | None) -> Any:
    """The first JSON object or array in ``text``, tolerating fences, prose and small syntax slips.

    Strict parsing is tried on every candidate first; only then ``json_repair`` (trailing commas,
    single quotes, comments), longest candidate first so a stray ``[note]`` in prose loses to the
    real answer, and only on candidates whose brackets balance: repairing a reply that was cut
    off would silently drop its tail.
    """
    if not text or not text.strip():
        raise OutputInvalid("the reply was empty; answer with the JSON only")
    candidates: list[str] = []
    cut_off = False
    for chunk in _strip_fences(text):
        spans, unclosed = _spans(chunk)
        cut_off = cut_off or unclosed
        candidates.extend(chunk[a:b] for a, b in spans)
    for candidate in candidates:
        try:
            return json.loads(candidate)
        except json.JSONDecodeError:
            continue
    for candidate in sorted(candidates, key=len, reverse=True):
        repaired = json_repair.loads(candidate)
        if isinstance(repaired, dict | list) and (repaired or candidate.replace(" ", "") in ("{}", "[]")):
            return repaired
    if cut_off:
        raise OutputInvalid("the JSON in the reply is incomplete (it was cut off); send the whole JSON")
    raise OutputInvalid("the reply contains no JSON object or array; answer with the JSON only")


def describe_validation_error(exc: ValidationError, limit: int = 8) -> str:
    lines = []
    for err in exc.errors()[:limit]:
        where = ".".join(str(p) for p in err["loc"]) or "(top level)"
        lines.append(f"- {where}: {err['msg']}")
    more = len(exc.errors()) - limit
    if more > 0:
        lines.append(f"- … and {more} more")
    return "\n".join(lines)


def validate(schema: type[M], data: Any) -> M:
    try:
        return schema.model_validate(data)
    except ValidationError as exc:
        raise OutputInvalid(
            "the JSON does not match the required format:\n" + describe_validation_error(exc)
        ) from None


def parse_reply(schema: type[M], text: str | None) -> M:
    return validate(schema, extract_json(text))


def reask_message(problem: str) -> Message:
    """The follow-up turn after an unusable reply: what was wrong, and to answer with JSON only."""
    return user(
        f"Your previous reply could not be used: {problem}\n"
        "Reply again with the complete answer as valid JSON in exactly the requested format, "
        "with no markdown and no extra text."
    )
