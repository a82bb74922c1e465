"""The Expense app's state: its records, option lists, and the money, date and query helpers it shares."""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import date, timedelta

CATEGORIES = ["Food", "Transport", "Housing", "Entertainment", "Health", "Shopping", "Utilities", "Other"]
CURRENCIES = [
    ("USD", "US Dollar ($)"),
    ("EUR", "Euro (EUR)"),
    ("GBP", "British Pound (GBP)"),
    ("CAD", "Canadian Dollar (C$)"),
    ("AUD", "Australian Dollar (A$)"),
    ("JPY", "Japanese Yen (JPY)"),
    ("INR", "Indian Rupee (INR)"),
    ("MMK", "Myanmar Kyat (MMK)"),
]
PREFIX = {"USD": "$", "CAD": "C$", "AUD": "A$"}
WEEK_STARTS = ["Monday", "Sunday", "Saturday"]
MONTHS = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]
PERIODS = ["This week", "This month", "All time"]


@dataclass
class Expense:
    id: int
    name: str
    cents: int
    category: str
    note: str
    day: date


@dataclass
class ExpenseState:
    expenses: list[Expense]
    next_id: int
    currency: str = "USD"
    first_day: str = "Monday"
    reminder: bool = False


def money(cents: int, currency: str) -> str:
    sign = "-" if cents < 0 else ""
    whole, frac = divmod(abs(cents), 100)
    body = f"{whole:,}.{frac:02d}"
    prefix = PREFIX.get(currency)
    return f"{sign}{prefix}{body}" if prefix else f"{sign}{body} {currency}"


_AMOUNT = re.compile(r"^\d{1,7}(\.\d{0,2})?$|^\.\d{1,2}$")


def parse_cents(text: str) -> int | None:
    """'12', '12.5', '$1,250.00' -> cents; None when not a positive amount with at most 2 decimals."""
    t = text.strip().replace(",", "").lstrip("$").strip()
    if not _AMOUNT.match(t):
        return None
    whole, _, frac = t.partition(".")
    cents = int(whole or "0") * 100 + int((frac + "00")[:2])
    return cents if cents > 0 else None


def week_start(today: date, first_day: str) -> date:
    first = {"Monday": 0, "Sunday": 6, "Saturday": 5}.get(first_day, 0)
    return today - timedelta(days=(today.weekday() - first) % 7)


def nice_date(d: date) -> str:
    return f"{d.strftime('%a')}, {MONTHS[d.month - 1]} {d.day}, {d.year}"


def short_date(d: date) -> str:
    return f"{MONTHS[d.month - 1]} {d.day}"


def find_expense(s: ExpenseState, expense_id: int | None) -> Expense | None:
    return next((e for e in s.expenses if e.id == expense_id), None)


def newest_first(items: list[Expense]) -> list[Expense]:
    return sorted(items, key=lambda e: (e.day, e.id), reverse=True)


def in_category(s: ExpenseState, cat: str | None) -> list[Expense]:
    return newest_first([e for e in s.expenses if cat is None or e.category == cat])


def search_expenses(s: ExpenseState, query: str) -> list[Expense]:
    q = query.strip().lower()
    return newest_first([e for e in s.expenses if q in e.name.lower()]) if q else []


def in_period(s: ExpenseState, tab: int, today: date) -> list[Expense]:
    if tab == 0:
        start = week_start(today, s.first_day)
        return [e for e in s.expenses if start <= e.day <= today]
    if tab == 1:
        return [
            e for e in s.expenses if (e.day.year, e.day.month) == (today.year, today.month) and e.day <= today
        ]
    return list(s.expenses)
