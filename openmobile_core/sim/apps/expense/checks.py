"""Expense's checker vocabulary: pure predicates over ``ExpenseState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

from openmobile_core.sim.apps.expense.state import CATEGORIES, CURRENCIES, WEEK_STARTS, Expense, ExpenseState
from openmobile_core.sim.vocab import C, EntityKind, P, makes, same, spec, uses


def _match(s: ExpenseState, name: str) -> list[Expense]:
    return [e for e in s.expenses if same(e.name, name)]


def _exists(s: ExpenseState, name: str, amount: float | None = None, category: str | None = None) -> bool:
    return any(
        (amount is None or e.cents == round(amount * 100)) and (category is None or e.category == category)
        for e in _match(s, name)
    )


ENTITIES = (EntityKind("expense", "expenses (name)", lambda s: [(e.name,) for e in s.expenses]),)

_EXPENSE = uses("expense", "name")
_CATEGORY = C("category", CATEGORIES)

CHECKERS = (
    spec(
        "expense_exists",
        "an expense named name exists (with that amount and category, if given)",
        _exists,
        P("name"),
        P("amount", "float", optional=True),
        C("category", CATEGORIES, optional=True),
        entity=makes("expense", "name"),
    ),
    spec(
        "expense_absent",
        "no expense is named name",
        lambda s, name: not _match(s, name),
        P("name"),
        entity=_EXPENSE,
    ),
    spec(
        "expense_amount_is",
        "the expense's amount is amount (in the currency's units)",
        lambda s, name, amount: any(e.cents == round(amount * 100) for e in _match(s, name)),
        P("name"),
        P("amount", "float"),
        entity=_EXPENSE,
    ),
    spec(
        "expense_category_is",
        "the expense is in category",
        lambda s, name, category: any(e.category == category for e in _match(s, name)),
        P("name"),
        _CATEGORY,
        entity=_EXPENSE,
    ),
    spec(
        "expense_note_contains",
        "the expense's note contains text",
        lambda s, name, text: any(text.lower() in e.note.lower() for e in _match(s, name)),
        P("name"),
        P("text"),
        entity=_EXPENSE,
    ),
    spec(
        "expense_date_is",
        "the expense is dated iso",
        lambda s, name, iso: any(e.day.isoformat() == iso for e in _match(s, name)),
        P("name"),
        P("iso", "date"),
        entity=_EXPENSE,
    ),
    spec(
        "expense_count_is",
        "exactly n expenses are recorded",
        lambda s, n: len(s.expenses) == n,
        P("n", "int"),
    ),
    spec(
        "category_total_is",
        "the expenses of category add up to amount",
        lambda s, category, amount: (
            sum(e.cents for e in s.expenses if e.category == category) == round(amount * 100)
        ),
        _CATEGORY,
        P("amount", "float"),
    ),
    spec(
        "currency_is",
        "the currency is code",
        lambda s, code: s.currency == code,
        C("code", [code for code, _ in CURRENCIES]),
    ),
    spec("first_day_is", "the week starts on day", lambda s, day: s.first_day == day, C("day", WEEK_STARTS)),
    spec("reminder_is", "the daily reminder is on or off", lambda s, on: s.reminder == on, P("on", "bool")),
)
