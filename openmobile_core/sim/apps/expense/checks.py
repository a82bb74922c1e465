"""Expense's checkers: pure predicates over ``ExpenseState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.apps.expense.state import Expense, ExpenseState


def _match(s: ExpenseState, name: str) -> list[Expense]:
    return [e for e in s.expenses if e.name.strip().lower() == name.strip().lower()]


def _exists(s: ExpenseState, name: str, amount: float | None = None, category: str | None = None) -> bool:
    return any(
        (amount is None or e.cents == round(amount * 100)) and (category is None or e.category == category)
        for e in _match(s, name)
    )


CHECKERS: dict[str, Callable[..., bool]] = {
    "expense_exists": _exists,
    "expense_absent": lambda s, name: not _match(s, name),
    "expense_amount_is": lambda s, name, amount: any(e.cents == round(amount * 100) for e in _match(s, name)),
    "expense_category_is": lambda s, name, cat: any(e.category == cat for e in _match(s, name)),
    "expense_note_contains": lambda s, name, text: any(
        text.lower() in e.note.lower() for e in _match(s, name)
    ),
    "expense_date_is": lambda s, name, iso: any(e.day.isoformat() == iso for e in _match(s, name)),
    "expense_count_is": lambda s, n: len(s.expenses) == n,
    "category_total_is": lambda s, cat, amount: (
        sum(e.cents for e in s.expenses if e.category == cat) == round(amount * 100)
    ),
    "currency_is": lambda s, code: s.currency == code,
    "first_day_is": lambda s, day: s.first_day == day,
    "reminder_is": lambda s, on: s.reminder == on,
}
