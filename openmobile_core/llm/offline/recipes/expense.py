"""Offline task recipes for Expense: recording, correcting and deleting expenses, settings, totals."""

from __future__ import annotations

from datetime import timedelta

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, nice_day, q, recipe
from openmobile_core.sim.apps.expense.state import CATEGORIES, CURRENCIES, WEEK_STARTS, money

_NEW = [
    ("Bike repair", 45.5, "Transport", "New chain and brake pads"),
    ("Concert tickets", 120.0, "Entertainment", "Two seats, balcony"),
    ("Pharmacy", 18.75, "Health", "Allergy tablets"),
    ("Hardware store", 32.4, "Shopping", "Paint and brushes"),
    ("Water bill", 61.2, "Utilities", "October"),
    ("Bakery", 9.8, "Food", "Birthday cake deposit"),
]


def _unique(c: RecipeCtx) -> list:
    count: dict[str, int] = {}
    for e in c.state.expenses:
        count[e.name.lower()] = count.get(e.name.lower(), 0) + 1
    return [e for e in c.state.expenses if count[e.name.lower()] == 1]


@recipe("expense.add", "add", "new expense", "amount", "category", "create")
def add(c: RecipeCtx) -> Draft | None:
    taken = {e.name.lower() for e in c.state.expenses}
    name, amount, cat, note = c.pick([n for n in _NEW if n[0].lower() not in taken])
    return Draft(
        f"Record an expense {q(name)} of {amount:.2f} in the {q(cat)} category with the note {q(note)}.",
        "The add-expense form takes name, amount, category and note.",
        (("expense_exists", (name, amount, cat)), ("expense_note_contains", (name, note))),
    )


@recipe("expense.delete", "delete", "remove", "expense")
def delete(c: RecipeCtx) -> Draft | None:
    e = c.maybe_pick(_unique(c))
    if e is None:
        return None
    return Draft(
        f"Delete the {q(e.name)} expense; it was entered by mistake.",
        f"{e.name} is in the expense list.",
        (("expense_absent", (e.name,)), ("expense_count_is", (len(c.state.expenses) - 1,))),
    )


@recipe("expense.fix_amount", "edit", "amount", "expense")
def fix_amount(c: RecipeCtx) -> Draft | None:
    e = c.maybe_pick(_unique(c))
    if e is None:
        return None
    amount = round(e.cents / 100 + c.pick([1.25, 3.5, 10.0, -0.5]), 2)
    if amount <= 0:
        return None
    return Draft(
        f"The {q(e.name)} expense was actually {amount:.2f}; correct its amount.",
        "Expenses can be edited from their detail page.",
        (("expense_amount_is", (e.name, amount)),),
    )


@recipe("expense.recategorize", "category", "edit", "expense")
def recategorize(c: RecipeCtx) -> Draft | None:
    e = c.maybe_pick(_unique(c))
    if e is None:
        return None
    cat = c.pick([x for x in CATEGORIES if x != e.category])
    return Draft(
        f"File the {q(e.name)} expense under {q(cat)} instead of {q(e.category)}.",
        "An expense's category is chosen in its editor.",
        (("expense_category_is", (e.name, cat)),),
    )


@recipe("expense.redate", "date", "edit", "day")
def redate(c: RecipeCtx) -> Draft | None:
    e = c.maybe_pick(_unique(c))
    if e is None:
        return None
    day = e.day - timedelta(days=c.rng.randrange(1, 6))
    return Draft(
        f"Change the date of {q(e.name)} to {nice_day(day)}, the day I really paid it.",
        "The editor has a date picker.",
        (("expense_date_is", (e.name, day.isoformat())),),
    )


@recipe("expense.currency", "settings", "currency", "week")
def currency(c: RecipeCtx) -> Draft | None:
    code, label = c.pick([x for x in CURRENCIES if x[0] != c.state.currency])
    day = c.pick([d for d in WEEK_STARTS if d != c.state.first_day])
    return Draft(
        f"Switch the Expense app's currency to {q(label)} and start its weeks on {q(day)}.",
        "Both are Expense settings.",
        (("currency_is", (code,)), ("first_day_is", (day,))),
    )


@recipe("expense.reminder", "settings", "reminder", "notification")
def reminder(c: RecipeCtx) -> Draft | None:
    return Draft(
        f"{'Turn on' if not c.state.reminder else 'Turn off'} the Expense app's 'Daily reminder' that nudges me to log my spending.",
        "The reminder is a switch in settings.",
        (("reminder_is", (not c.state.reminder,)),),
    )


@recipe("expense.ask_total", "total", "category", "statistics", "summary")
def ask_total(c: RecipeCtx) -> Draft | None:
    cat = c.maybe_pick(sorted({e.category for e in c.state.expenses}))
    if cat is None:
        return None
    total = sum(e.cents for e in c.state.expenses if e.category == cat)
    return Draft(
        f"How much have I spent in total on {q(cat)} according to the Expense app? Answer with the amount only.",
        "The category view sums the expenses.",
        (),
        money(total, c.state.currency),
    )


@recipe("expense.ask_biggest", "expense", "list", "amount", "history")
def ask_biggest(c: RecipeCtx) -> Draft | None:
    if not c.state.expenses:
        return None
    top = max(c.state.expenses, key=lambda e: (e.cents, -e.id))
    return Draft(
        "Looking at 'All time' in the Expense app, which recorded expense has the largest amount? Answer with its name only.",
        "The expense list shows every amount.",
        (),
        top.name,
    )


RECIPES = (add, delete, fix_amount, recategorize, redate, currency, reminder, ask_total, ask_biggest)
