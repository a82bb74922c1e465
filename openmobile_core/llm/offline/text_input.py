"""Offline text input: a realistic, fictional value chosen from the field's hints, reproducible per seed."""

from __future__ import annotations

import datetime as dt
import random
import re
from collections.abc import Callable

from openmobile_core.llm.prompts.text_input import TextInputRequest, TextValue

FIRST_NAMES = (
    "Alice", "Bruno", "Chen", "Daria", "Elena", "Farid", "Grace", "Hiro", "Ines", "Jonas",
    "Kavya", "Liam", "Maya", "Noah", "Olga", "Pedro", "Quinn", "Rosa", "Sami", "Tara",
)  # fmt: skip
LAST_NAMES = (
    "Anders", "Baker", "Costa", "Dubois", "Evans", "Fischer", "Garcia", "Haddad", "Ito", "Jensen",
    "Kowalski", "Lopez", "Moreau", "Nakamura", "Okafor", "Patel", "Rossi", "Schmidt", "Tanaka", "Weber",
)  # fmt: skip
TITLES = (
    "Team meeting", "Dentist appointment", "Grocery run", "Project review", "Birthday dinner",
    "Gym session", "Book club", "Car service", "Flight to Lisbon", "Quarterly report",
)  # fmt: skip
MESSAGES = (
    "See you at 6 tonight?", "Running ten minutes late.", "Can you send me the notes from today?",
    "Thanks for dinner yesterday!", "Don't forget the keys.", "Meeting moved to Thursday.",
)  # fmt: skip
NOTES = (
    "Buy milk, eggs and bread on the way home.", "Call the landlord about the heating.",
    "Ideas for the weekend trip: hiking, museum, picnic.", "Renew the library books by Friday.",
    "Draft agenda: budget, hiring, roadmap.",
)  # fmt: skip
STREETS = ("Oak Street", "Maple Avenue", "Harbor Road", "Elm Lane", "Station Square", "Hillside Drive")
CITIES = ("Lisbon", "Osaka", "Toronto", "Nairobi", "Oslo", "Porto", "Austin", "Leeds")
CATEGORIES = ("Food", "Work", "Travel", "Health", "Home", "Shopping")
SEARCH_TERMS = ("meeting", "Alice", "groceries", "report", "birthday", "settings")


def _name(rng: random.Random) -> tuple[str, str]:
    return rng.choice(FIRST_NAMES), rng.choice(LAST_NAMES)


def _date(rng: random.Random, hints: str) -> str:
    day = dt.date(2025, 1, 1) + dt.timedelta(days=rng.randrange(365))
    if "dd/mm" in hints:
        return day.strftime("%d/%m/%Y")
    if "mm/dd" in hints:
        return day.strftime("%m/%d/%Y")
    return day.isoformat()


Maker = Callable[[random.Random, str], str]

# (pattern over the hints, value maker); first match wins, so specific patterns come first.
_RULES: tuple[tuple[re.Pattern[str], Maker], ...] = tuple(
    (re.compile(pattern), maker)
    for pattern, maker in (
        (r"e-?mail", lambda r, h: "{}.{}@example.com".format(*(p.lower() for p in _name(r)))),
        (
            r"pass(word|code)|\bpin\b",
            lambda r, h: f"{r.choice(('Sunflower', 'Harbor', 'Maple'))}-{r.randint(10, 99)}",
        ),
        (
            r"\burl\b|website|web site|\blink\b",
            lambda r, h: f"https://example.org/{r.choice(('docs', 'blog', 'shop'))}",
        ),
        (r"first ?name|given name", lambda r, h: _name(r)[0]),
        (r"last ?name|surname|family name", lambda r, h: _name(r)[1]),
        (r"quantity|\bqty\b|\bcount\b|how many|number of", lambda r, h: str(r.randint(1, 12))),
        (
            r"phone|mobile|\btel\b|telephone|\bcell\b|\bnumber\b|^to\b|recipient",
            lambda r, h: f"+1 555-01{r.randint(0, 99):02d}",
        ),
        (
            r"amount|price|cost|total|expense|\bsum\b|budget|salary|\bfee\b|[$€£]",
            lambda r, h: f"{r.randint(3, 250)}.{r.choice((0, 25, 50, 99)):02d}",
        ),
        (r"duration|minutes|\bmins?\b", lambda r, h: str(r.choice((15, 30, 45, 60, 90)))),
        (r"date|birthday|\bdue\b|\bday\b|yyyy|dd/mm|mm/dd", _date),
        (
            r"\btime\b|\bhour\b|alarm|hh:mm",
            lambda r, h: f"{r.randint(6, 21):02d}:{r.choice((0, 15, 30, 45)):02d}",
        ),
        (r"\bcity\b|\btown\b", lambda r, h: r.choice(CITIES)),
        (r"\bzip\b|postal|post ?code", lambda r, h: str(r.randint(10000, 99999))),
        (
            r"address|location|street|place|venue|where",
            lambda r, h: f"{r.randint(1, 250)} {r.choice(STREETS)}",
        ),
        (r"\bname\b|contact|person", lambda r, h: " ".join(_name(r))),
        (r"category|\btag\b|\bgroup\b|\blabel\b", lambda r, h: r.choice(CATEGORIES)),
        (r"search|query|\bfind\b", lambda r, h: r.choice(SEARCH_TERMS)),
        (r"message|\bsms\b|\breply\b|\bchat\b|compose", lambda r, h: r.choice(MESSAGES)),
        (r"\bnote|description|details|content|comment|memo|\bbody\b|\btext\b", lambda r, h: r.choice(NOTES)),
        (r"title|subject|heading|event|\btask\b|\bitem\b", lambda r, h: r.choice(TITLES)),
    )
)


def choose_text(request: TextInputRequest) -> str:
    """The value to type: from the first rule matching the field's hints, else a short title."""
    hints = request.hints
    key = "|".join(
        (str(request.seed), request.app_name, request.resource_id, request.text, request.content_desc)
    )
    rng = random.Random(key)  # str seeds hash stably across processes
    for pattern, maker in _RULES:
        if pattern.search(hints):
            return maker(rng, hints)
    return rng.choice(TITLES)


class HintTextInput:
    """The offline ``text_input``."""

    prompt_id = "text_input"
    name = "offline:hint-text"

    def run(self, inputs: TextInputRequest) -> TextValue:
        return TextValue(choose_text(inputs))
