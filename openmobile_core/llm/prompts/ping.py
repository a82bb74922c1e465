"""A tiny structured call for ``openmobile llm check``: proves the endpoint, the key and JSON replies work."""

from __future__ import annotations

from dataclasses import dataclass

from openmobile_core.llm.messages import Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply


@dataclass(frozen=True, slots=True)
class PingInput:
    nonce: str = ""  # vary it to bypass the cache on purpose


@dataclass(frozen=True, slots=True)
class Pong:
    ok: bool


class PongOut(Reply):
    ok: bool


class PingPrompt(Prompt[PingInput, Pong], id="ping", version="1", role="judge", schema=PongOut):
    def format_input(self, inputs: PingInput) -> list[Message]:
        text = 'Reply with exactly this JSON and nothing else: {"ok": true}'
        if inputs.nonce:
            text += f"\n(check {inputs.nonce})"
        return [system("You are a health check. Answer with JSON only."), user(text)]

    def format_output(self, parsed: PongOut, inputs: PingInput) -> Pong:
        return Pong(parsed.ok)


PING = PingPrompt()
