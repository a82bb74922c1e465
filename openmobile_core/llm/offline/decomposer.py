"""The offline ``functionality_decompose``: a rule-based decomposer over verbs and slots (not a model).

It finds the app from the package hint or app words, the object the task acts on, the action verbs
(create, delete, edit, toggle, send, read …) and the slots the instruction fills (title, date, time,
duration, text, recipient …), and names one functionality per verb and slot. It is a transparent
baseline for the coverage analysis: a model decomposer (``models.decomposer``) splits finer.
"""

from __future__ import annotations

import re

from openmobile_core.llm.prompts.functionality_decompose import DecomposeInput, Decomposition

# (app kind, words that name it in an instruction or a package name), most specific first.
_APPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("calendar", ("calendar", "event", "schedule", "meeting", "appointment")),
    ("sms", ("smsmessenger", "sms", "text message", "message", "reply to", "text the")),
    ("markor", ("markor", "note")),
    ("expense", ("expense",)),
    ("clock", ("deskclock", "alarm", "timer", "stopwatch", "clock")),
    ("contacts", ("contact",)),
    ("tasks", ("org.tasks", "tasks app", "to-do", "todo", "task")),
    ("settings", ("settings", "wifi", "wi-fi", "bluetooth", "brightness", "airplane", "volume", "ringtone")),
)
# Objects an action acts on, and the word the functionality uses for each.
_OBJECTS: tuple[tuple[str, str], ...] = (
    ("event", "event"),
    ("meeting", "event"),
    ("appointment", "event"),
    ("alarm", "alarm"),
    ("timer", "timer"),
    ("stopwatch", "stopwatch"),
    ("contact", "contact"),
    ("expense", "expense"),
    ("note", "note"),
    ("folder", "folder"),
    ("file", "file"),
    ("message", "message"),
    ("playlist", "playlist"),
    ("recipe", "recipe"),
    ("task", "task"),
    ("to-do", "task"),
    ("marker", "marker"),
    ("track", "track"),
    ("drawing", "drawing"),
    ("wifi", "wifi"),
    ("wi-fi", "wifi"),
    ("bluetooth", "bluetooth"),
    ("brightness", "brightness"),
)
_DEFAULT_OBJECT = {
    "calendar": "event",
    "sms": "message",
    "markor": "note",
    "expense": "expense",
    "clock": "alarm",
    "contacts": "contact",
    "tasks": "task",
    "settings": "setting",
    "other": "item",
}
_VERBS: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("create", re.compile(r"\b(create|add|new|make|record|save a|schedule|set up)\b")),
    ("delete", re.compile(r"\b(delete|remove|clear|erase)\b")),
    ("rename", re.compile(r"\b(rename|change (?:its|the) name)\b")),
    ("edit", re.compile(r"\b(edit|update|change|modify|append|merge)\b")),
    ("move", re.compile(r"\b(move)\b")),
    ("copy", re.compile(r"\b(copy|duplicate)\b")),
    ("share", re.compile(r"\b(share|forward)\b")),
    ("send", re.compile(r"\b(send|text|resend)\b")),
    ("reply", re.compile(r"\b(reply)\b")),
    ("mark", re.compile(r"\b(mark|complete|check off)\b")),
    ("turn on", re.compile(r"\b(turn (?:\w+ )?on|turn on|enable|switch on)\b")),
    ("turn off", re.compile(r"\b(turn (?:\w+ )?off|turn off|disable|switch off)\b")),
    ("set", re.compile(r"\b(set|adjust) (?:the )?(brightness|volume|ringtone)|\bturn brightness\b")),
    ("open", re.compile(r"^open\b|\bopen the\b")),
    ("search", re.compile(r"\b(search|find|look up)\b")),
)
_QUESTION = re.compile(r"\?|^(how|what|which|who|when|where|is|are|do|does)\b")
_SLOTS: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("title", re.compile(r"\b(titled|title|named|called|name it|with the name)\b")),
    ("description", re.compile(r"\bdescription\b")),
    (
        "date",
        re.compile(
            r"\b(today|tomorrow|yesterday|monday|tuesday|wednesday|thursday|friday|saturday|sunday|week|"
            r"january|february|march|april|may|june|july|august|september|october|november|december|"
            r"\d{4}-\d{2}-\d{2})\b"
        ),
    ),
    ("start time", re.compile(r"\bat \d{1,2}(?::\d{2})?\s*(?:h|am|pm)?\b|\b\d{1,2}:\d{2}\b")),
    ("duration", re.compile(r"\b(last(?:s)? for|duration|\d+\s*(?:mins?|minutes|hours?|hrs?))\b")),
    ("repetition", re.compile(r"\b(recurring|recurs|repeat|every day|daily|weekly)\b")),
    ("location", re.compile(r"\blocation\b")),
    ("text", re.compile(r"\b(with (?:the )?(?:following )?(?:text|message|content)|text:|message:)")),
    ("recipient", re.compile(r"\+?\d{10,}|\bto [A-Z][a-z]+ [A-Z][a-z]+")),
    ("amount", re.compile(r"\$\s?\d|\bamount\b|\bprice\b")),
    ("category", re.compile(r"\bcategory\b")),
    ("priority", re.compile(r"\bpriority\b")),
    ("due date", re.compile(r"\bdue\b")),
    ("label", re.compile(r"\blabel\b")),
    ("phone number", re.compile(r"\bphone number\b|\bnumber \+?\d")),
    ("email", re.compile(r"\bemail\b")),
    ("folder", re.compile(r"\b(in|to|from) (?:the )?folder\b|\bfolder\b")),
)


def _app(text: str, hint: str) -> str:
    for source in (hint.lower(), text):
        for kind, words in _APPS:
            if source and any(w in source for w in words):
                return kind
    return "other"


def _object(text: str, app: str) -> str:
    first: tuple[int, str] | None = None
    for word, name in _OBJECTS:
        m = re.search(rf"\b{re.escape(word)}s?\b", text)
        if m and (first is None or m.start() < first[0]):
            first = (m.start(), name)
    return first[1] if first else _DEFAULT_OBJECT[app]


def decompose(instruction: str, app_hint: str = "") -> Decomposition:
    """The rules applied to one instruction; always at least one functionality."""
    text = " ".join(instruction.split())
    lower = text.lower()
    app = _app(lower, app_hint)
    obj = _object(lower, app)
    qualified = f"calendar {obj}" if app == "calendar" and obj == "event" else obj
    out: list[str] = []
    verbs = [name for name, pattern in _VERBS if pattern.search(lower)]
    for verb in verbs:
        if verb in ("turn on", "turn off"):
            out.append(f"{verb} {obj}")
        elif verb == "set":
            out.append(f"set {obj}")
        elif verb == "open":
            out.append(f"open {app if app != 'other' else obj}")
        else:
            out.append(f"{verb} {qualified if verb == 'create' else obj}")
    if _QUESTION.search(lower) or not verbs:
        out.append(f"view {obj} details" if _QUESTION.search(lower) else f"open {obj}")
    for slot, pattern in _SLOTS:
        source = text if slot == "recipient" else lower
        if pattern.search(source) and slot != obj:
            out.append(f"set {obj} {slot}" if verbs else f"filter {obj}s by {slot}")
    return Decomposition(app, tuple(dict.fromkeys(out)))


class RuleDecomposer:
    """Honestly named: its output is labelled ``offline:rules``, never a model's."""

    prompt_id = "functionality_decompose"
    name = "offline:rules"

    def run(self, inputs: DecomposeInput) -> Decomposition:
        return decompose(inputs.instruction, inputs.app_hint)
