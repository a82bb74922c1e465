"""The Expense app's seed data: a couple of months of rent and everyday expenses drawn from the rng."""

from __future__ import annotations

import random
from datetime import date, datetime, timedelta

from openmobile_core.sim.apps.expense.state import CATEGORIES, Expense, ExpenseState


def seed_state(rng: random.Random, now: datetime) -> ExpenseState:
    rows = seed_expenses(rng, now)
    expenses = [Expense(i + 1, *row) for i, row in enumerate(rows)]
    return ExpenseState(
        expenses=expenses,
        next_id=len(expenses) + 1,
        currency=rng.choice(["USD", "USD", "USD", "EUR", "CAD"]),
        first_day=rng.choice(["Monday", "Sunday"]),
        reminder=rng.random() < 0.3,
    )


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
