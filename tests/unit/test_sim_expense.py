"""Expense on the simulated phone: add/edit/delete through the form, pickers, filters, search, statistics."""

from __future__ import annotations

from datetime import date

import pytest

from openmobile_core.sim.apps.expense_data import money, parse_cents, week_start
from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import Phone
from openmobile_core.ui.hierarchy import parse_hierarchy

EXPENSE = "com.arduia.expense"


def _els(phone: Phone):
    return parse_hierarchy(phone.hierarchy())


def _find(phone: Phone, text: str):
    """The topmost (last drawn) element showing ``text``."""
    for e in reversed(_els(phone)):
        if e.text == text or e.content_desc == text:
            return e
    raise AssertionError(f"no {text!r} on {phone.frame().state_id}")


def _tap(phone: Phone, text: str) -> None:
    phone.tap(*_find(phone, text).bounds.center)


def _by_rid(phone: Phone, rid: str):
    return [e for e in _els(phone) if e.resource_id == f"{EXPENSE}:id/{rid}"]


def _type_into(phone: Phone, rid: str, text: str) -> None:
    field = next(e for e in _by_rid(phone, rid) if e.is_editable)
    phone.tap(*field.bounds.center)
    phone.clear_text()
    phone.type_text(text)
    phone.press_key("back")  # hide the keyboard


def _row_titles(phone: Phone) -> list[str]:
    rows = _by_rid(phone, "expense_row")
    titles = _by_rid(phone, "title")
    return [t.text for t in titles if any(r.bounds.contains(*t.bounds.center) for r in rows)]


def _row_subtitles(phone: Phone) -> list[str]:
    rows = _by_rid(phone, "expense_row")
    return [
        t.text for t in _by_rid(phone, "summary") if any(r.bounds.contains(*t.bounds.center) for r in rows)
    ]


def _check(phone: Phone, name: str, *args) -> bool:
    return Check(EXPENSE, name, args)(phone)


def _template(phone: Phone) -> str:
    return phone.frame().screen.template_id


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(EXPENSE)
    return p


def test_seeded_expenses_are_realistic():
    s = Phone(seed=0).app_state(EXPENSE)
    assert 20 <= len(s.expenses) <= 45
    today = date(2026, 10, 15)
    assert all(0 <= (today - e.day).days <= 62 for e in s.expenses)
    assert len({e.category for e in s.expenses}) >= 5
    assert Phone(seed=0).app_state(EXPENSE) == s != Phone(seed=4).app_state(EXPENSE)


def test_money_and_amount_parsing():
    assert money(123450, "USD") == "$1,234.50" and money(5, "EUR") == "0.05 EUR"
    assert parse_cents("12") == 1200 and parse_cents("12.5") == 1250 and parse_cents("$1,250.00") == 125000
    assert parse_cents("0") is None and parse_cents("1.234") is None and parse_cents("abc") is None


def test_home_totals_match_state(phone):
    s = phone.app_state(EXPENSE)
    today = date(2026, 10, 15)
    start = week_start(today, s.first_day)
    week = sum(e.cents for e in s.expenses if start <= e.day <= today)
    month = sum(e.cents for e in s.expenses if e.day.month == 10 and e.day.year == 2026)
    assert [e.text for e in _by_rid(phone, "total")] == [money(week, s.currency), money(month, s.currency)]


def test_add_expense_with_category_and_date(phone):
    _tap(phone, "Add expense")
    assert phone.frame().state_id == "expense.form"
    _type_into(phone, "name", "Taxi to airport")
    _type_into(phone, "amount", "42.5")
    _tap(phone, "Category")
    assert _template(phone) == "expense.category"
    _tap(phone, "Transport")
    assert _template(phone) == "expense.form"
    _tap(phone, "Date")
    assert _template(phone) == "expense.date"
    _tap(phone, "14")  # the day wheel's upper neighbour: one day back
    _tap(phone, "Sep")  # the month wheel's upper neighbour
    assert _find(phone, "Mon, Sep 14, 2026")
    _tap(phone, "OK")
    assert "Mon, Sep 14, 2026" in [e.text for e in _els(phone)]
    _type_into(phone, "note", "Early flight")
    _tap(phone, "Save")
    assert _check(phone, "expense_exists", "Taxi to airport", 42.5, "Transport")
    assert _check(phone, "expense_date_is", "Taxi to airport", "2026-09-14")
    assert _check(phone, "expense_note_contains", "Taxi to airport", "flight")
    assert _template(phone) == "expense.home"


def test_invalid_amount_shows_error_and_saves_nothing(phone):
    n = len(phone.app_state(EXPENSE).expenses)
    _tap(phone, "Add expense")
    _type_into(phone, "name", "Mystery")
    _type_into(phone, "amount", "12.345")
    _tap(phone, "Save")
    assert _template(phone) == "expense.form"
    assert _by_rid(phone, "error")[0].text.startswith("Enter an amount")
    assert _check(phone, "expense_count_is", n) and _check(phone, "expense_absent", "Mystery")


def test_edit_expense_prefilled(phone):
    first = _row_titles(phone)[0]
    _tap(phone, first)
    assert _template(phone) == "expense.detail"
    _tap(phone, "Edit")
    assert phone.frame().state_id == "expense.form#edit"
    eid = phone.s.stacks[EXPENSE][-1].args["expense"]  # names can repeat: the one the form edits
    e = next(x for x in phone.app_state(EXPENSE).expenses if x.id == eid)
    assert e.name == first
    assert next(f for f in _by_rid(phone, "amount") if f.is_editable).text == f"{e.cents / 100:.2f}"
    _type_into(phone, "amount", "99.99")
    _tap(phone, "Save")
    assert _template(phone) == "expense.detail"
    assert e.cents == 9999 and _check(phone, "expense_amount_is", first, 99.99)
    assert money(9999, phone.app_state(EXPENSE).currency) in [x.text for x in _els(phone)]


def test_delete_expense_with_confirmation(phone):
    _tap(phone, "See all expenses")
    name = _row_titles(phone)[0]
    _tap(phone, name)
    _tap(phone, "Delete")
    assert _template(phone) == "expense.delete"
    _tap(phone, "CANCEL")
    assert _template(phone) == "expense.detail"
    _tap(phone, "Delete")
    same = [e for e in phone.app_state(EXPENSE).expenses if e.name == name]
    _tap(phone, "DELETE")
    assert _template(phone) == "expense.list"
    left = [e for e in phone.app_state(EXPENSE).expenses if e.name == name]
    assert len(left) == len(same) - 1
    if not left:
        assert _check(phone, "expense_absent", name)


def test_list_scrolls_and_chips_filter(phone):
    _tap(phone, "See all expenses")
    before = _row_titles(phone)
    phone.swipe(540, 1900, 540, 900)
    after = _row_titles(phone)
    assert after != before
    _tap(phone, "Food")
    assert phone.frame().state_id == "expense.list#filtered"
    subs = _row_subtitles(phone)
    assert subs and all(s.startswith("Food ·") for s in subs)
    _tap(phone, "All")
    assert phone.frame().state_id == "expense.list"
    assert any(not s.startswith("Food") for s in _row_subtitles(phone))


def test_search_filters_by_name(phone):
    _tap(phone, "Search")
    field = next(e for e in _els(phone) if e.is_editable)
    phone.tap(*field.bounds.center)
    name = phone.app_state(EXPENSE).expenses[0].name
    phone.type_text(name[:4].lower())
    hits = _row_titles(phone)
    assert name in hits and all(name[:4].lower() in h.lower() for h in hits)
    phone.clear_text()
    phone.type_text("qqqq")
    assert "No matching expenses" in [e.text for e in _els(phone)]


def test_statistics_bars_are_proportional(phone):
    _tap(phone, "More options")
    _tap(phone, "Statistics")
    assert phone.frame().state_id == "expense.stats#month"
    _tap(phone, "All time")
    assert phone.frame().state_id == "expense.stats#all"
    s = phone.app_state(EXPENSE)
    totals = {}
    for e in s.expenses:
        totals[e.category] = totals.get(e.category, 0) + e.cents
    cats = [e.text for e in _by_rid(phone, "category")]
    assert cats == sorted(totals, key=lambda c: -totals[c])[: len(cats)]
    bars = [e.bounds.right - e.bounds.left for e in _by_rid(phone, "bar")]
    assert bars == sorted(bars, reverse=True) and bars[0] > 2 * bars[-1]
    _tap(phone, cats[0])
    assert phone.frame().state_id == "expense.list#filtered"


def test_settings_currency_and_first_day(phone):
    _tap(phone, "More options")
    _tap(phone, "Settings")
    _tap(phone, "Currency")
    _tap(phone, "Euro (EUR)")
    assert _check(phone, "currency_is", "EUR")
    _tap(phone, "First day of week")
    _tap(phone, "Saturday")
    assert _check(phone, "first_day_is", "Saturday")
    before = phone.app_state(EXPENSE).reminder
    _tap(phone, "Daily reminder")
    assert _check(phone, "reminder_is", not before)
    phone.press_key("back")
    assert all(t.text.endswith(" EUR") for t in _by_rid(phone, "total"))


def test_category_total_checker(phone):
    s = phone.app_state(EXPENSE)
    food = sum(e.cents for e in s.expenses if e.category == "Food")
    assert _check(phone, "category_total_is", "Food", food / 100)
    assert not _check(phone, "category_total_is", "Food", food / 100 + 1)
