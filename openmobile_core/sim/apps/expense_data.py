"""The Expense app's typed state, seed data, and the money, date and query helpers it shares."""

from __future__ import annotations

import random
import re
from dataclasses import dataclass
from datetime import date, datetime, timedelta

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

# category -> (name, low, high, note options)
ITEMS: dict[str, list[tuple[str, float, float, list[str]]]] = {
    "Food": [
        ("Groceries at Trader Joe's", 35, 120, ["Weekly shop", ""]),
        ("Lunch at Chipotle", 9, 16, ["", "With Sam"]),
        ("Coffee at Blue Bottle", 4, 7, [""]),
        ("Dinner with friends", 40, 95, ["Split the bill", "Birthday dinner", ""]),
        ("Pizza delivery", 18, 34, ["Friday night", ""]),
        ("Bakery", 5, 14, [""]),
        ("Sushi takeout", 22, 48, [""]),
        ("Farmers market", 12, 40, ["Vegetables and eggs", ""]),
    ],
    "Transport": [
        ("Uber ride", 9, 32, ["To the airport", "Late night", ""]),
        ("Gas station", 38, 70, ["Full tank", ""]),
        ("Metro card top-up", 20, 40, [""]),
        ("Parking downtown", 6, 22, [""]),
        ("Train ticket", 15, 65, ["Weekend trip", ""]),
    ],
    "Housing": [
        ("Home insurance", 28, 45, ["Monthly premium"]),
        ("IKEA furniture", 60, 240, ["Bookshelf", "Desk lamp and chair"]),
        ("Hardware store", 12, 55, ["Paint and brushes", ""]),
    ],
    "Entertainment": [
        ("Movie tickets", 14, 32, ["Two tickets", ""]),
        ("Netflix subscription", 15.49, 15.49, ["Monthly"]),
        ("Spotify Premium", 11.99, 11.99, ["Monthly"]),
        ("Concert tickets", 55, 160, ["", "Front row"]),
        ("Bowling night", 20, 45, [""]),
        ("Steam game", 10, 60, [""]),
    ],
    "Health": [
        ("Pharmacy", 8, 40, ["Allergy medicine", ""]),
        ("Gym membership", 39.99, 39.99, ["Monthly"]),
        ("Dentist copay", 25, 60, ["Cleaning"]),
        ("Vitamins", 12, 28, [""]),
    ],
    "Shopping": [
        ("Amazon order", 15, 90, ["Phone charger", "Kitchen stuff", ""]),
        ("New running shoes", 70, 140, [""]),
        ("Birthday gift", 25, 80, ["For Mom", "For Alex", ""]),
        ("Bookstore", 12, 45, [""]),
        ("Target run", 20, 75, ["Household items", ""]),
    ],
    "Utilities": [
        ("Electricity bill", 55, 110, ["Monthly"]),
        ("Internet bill", 59.99, 59.99, ["Fiber 500"]),
        ("Water bill", 25, 48, [""]),
        ("Phone bill", 35, 55, [""]),
    ],
    "Other": [
        ("Haircut", 25, 45, [""]),
        ("Dry cleaning", 12, 30, [""]),
        ("Charity donation", 10, 50, ["Red Cross", ""]),
        ("Post office", 4, 18, ["Sent a parcel", ""]),
    ],
}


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


def seed_expenses(rng: random.Random, now: datetime) -> list[tuple[str, int, str, str, date]]:
    """(name, cents, category, note, date) over the last ~60 days, newest last, 20-45 of them."""
    today = now.date()
    out: list[tuple[str, int, str, str, date]] = []
    # monthly fixed costs on the 1st
    for first in (date(today.year, today.month, 1), _month_before(today)):
        out.append(("Rent", rng.choice([1250, 1400, 1550, 1725]) * 100, "Housing", "Monthly rent", first))
    weights = [9, 5, 1, 4, 2, 3, 2, 2]
    for _ in range(rng.randint(18, 40)):
        cat = rng.choices(CATEGORIES, weights=weights)[0]
        name, low, high, notes = rng.choice(ITEMS[cat])
        cents = round(rng.uniform(low, high) * 100) if low != high else round(low * 100)
        back = rng.randint(0, 6) if rng.random() < 0.2 else rng.randint(0, 60)
        out.append((name, cents, cat, rng.choice(notes), today - timedelta(days=back)))
    out.sort(key=lambda e: (e[4], e[0]))
    return out


def _month_before(today: date) -> date:
    return date(today.year - 1, 12, 1) if today.month == 1 else date(today.year, today.month - 1, 1)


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
