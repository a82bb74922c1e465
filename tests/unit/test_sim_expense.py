"""Expense on the simulated phone: add/edit/delete through the form, pickers, filters, search, statistics."""

from __future__ import annotations

from datetime import date

from openmobile_core.sim.apps.expense.state import money, parse_cents, week_start
from openmobile_core.sim.phone import Phone
from tests.sim_driver import SimDriver, app_fixtures

EXPENSE = "com.arduia.expense"


def _in_rows(d: SimDriver, rid: str) -> list[str]:
    """Texts of the ``rid`` views inside expense rows, top to bottom."""
    rows = d.find_all(rid="expense_row")
    return [t.text for t in d.find_all(rid=rid) if any(r.bounds.contains(*t.bounds.center) for r in rows)]


def _row_titles(d: SimDriver) -> list[str]:
    return _in_rows(d, "title")


def _row_subtitles(d: SimDriver) -> list[str]:
    return _in_rows(d, "summary")


def _template(d: SimDriver) -> str:
    return d.phone.frame().screen.template_id


phone, d = app_fixtures(EXPENSE)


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


def test_home_totals_match_state(d):
    s = d.state()
    today = date(2026, 10, 15)
    start = week_start(today, s.first_day)
    week = sum(e.cents for e in s.expenses if start <= e.day <= today)
    month = sum(e.cents for e in s.expenses if e.day.month == 10 and e.day.year == 2026)
    assert d.texts("total") == [money(week, s.currency), money(month, s.currency)]


def test_add_expense_with_category_and_date(phone, d):
    d.tap("Add expense", topmost=True)
    assert phone.frame().state_id == "expense.form"
    d.type_into("name", "Taxi to airport", submit=True)
    d.type_into("amount", "42.5", submit=True)
    d.tap("Category", topmost=True)
    assert _template(d) == "expense.category"
    d.tap("Transport", topmost=True)
    assert _template(d) == "expense.form"
    d.tap("Date", topmost=True)
    assert _template(d) == "expense.date"
    d.tap("14", topmost=True)  # the day wheel's upper neighbour: one day back
    d.tap("Sep", topmost=True)  # the month wheel's upper neighbour
    assert d.get("Mon, Sep 14, 2026", topmost=True)
    d.tap("OK", topmost=True)
    assert "Mon, Sep 14, 2026" in [e.text for e in d.elements()]
    d.type_into("note", "Early flight", submit=True)
    d.tap("Save", topmost=True)
    assert d.check("expense_exists", "Taxi to airport", 42.5, "Transport")
    assert d.check("expense_date_is", "Taxi to airport", "2026-09-14")
    assert d.check("expense_note_contains", "Taxi to airport", "flight")
    assert _template(d) == "expense.home"


def test_invalid_amount_shows_error_and_saves_nothing(d):
    n = len(d.state().expenses)
    d.tap("Add expense", topmost=True)
    d.type_into("name", "Mystery", submit=True)
    d.type_into("amount", "12.345", submit=True)
    d.tap("Save", topmost=True)
    assert _template(d) == "expense.form"
    assert d.find_all(rid="error")[0].text.startswith("Enter an amount")
    assert d.check("expense_count_is", n) and d.check("expense_absent", "Mystery")


def test_edit_expense_prefilled(phone, d):
    first = _row_titles(d)[0]
    d.tap(first, topmost=True)
    assert _template(d) == "expense.detail"
    d.tap("Edit", topmost=True)
    assert phone.frame().state_id == "expense.form#edit"
    eid = phone.s.stacks[EXPENSE][-1].args["expense"]  # names can repeat: the one the form edits
    e = next(x for x in d.state().expenses if x.id == eid)
    assert e.name == first
    assert next(f for f in d.find_all(rid="amount") if f.is_editable).text == f"{e.cents / 100:.2f}"
    d.type_into("amount", "99.99", submit=True)
    d.tap("Save", topmost=True)
    assert _template(d) == "expense.detail"
    assert e.cents == 9999 and d.check("expense_amount_is", first, 99.99)
    assert money(9999, d.state().currency) in [x.text for x in d.elements()]


def test_delete_expense_with_confirmation(d):
    d.tap("See all expenses", topmost=True)
    name = _row_titles(d)[0]
    d.tap(name, topmost=True)
    d.tap("Delete", topmost=True)
    assert _template(d) == "expense.delete"
    d.tap("CANCEL", topmost=True)
    assert _template(d) == "expense.detail"
    d.tap("Delete", topmost=True)
    same = [e for e in d.state().expenses if e.name == name]
    d.tap("DELETE", topmost=True)
    assert _template(d) == "expense.list"
    left = [e for e in d.state().expenses if e.name == name]
    assert len(left) == len(same) - 1
    if not left:
        assert d.check("expense_absent", name)


def test_list_scrolls_and_chips_filter(phone, d):
    d.tap("See all expenses", topmost=True)
    before = _row_titles(d)
    phone.swipe(540, 1900, 540, 900)
    after = _row_titles(d)
    assert after != before
    d.tap("Food", topmost=True)
    assert phone.frame().state_id == "expense.list#filtered"
    subs = _row_subtitles(d)
    assert subs and all(s.startswith("Food ·") for s in subs)
    d.tap("All", topmost=True)
    assert phone.frame().state_id == "expense.list"
    assert any(not s.startswith("Food") for s in _row_subtitles(d))


def test_search_filters_by_name(phone, d):
    d.tap("Search", topmost=True)
    field = next(e for e in d.elements() if e.is_editable)
    phone.tap(*field.bounds.center)
    name = d.state().expenses[0].name
    phone.type_text(name[:4].lower())
    hits = _row_titles(d)
    assert name in hits and all(name[:4].lower() in h.lower() for h in hits)
    phone.clear_text()
    phone.type_text("qqqq")
    assert "No matching expenses" in [e.text for e in d.elements()]


def test_statistics_bars_are_proportional(phone, d):
    d.tap("More options", topmost=True)
    d.tap("Statistics", topmost=True)
    assert phone.frame().state_id == "expense.stats#month"
    d.tap("All time", topmost=True)
    assert phone.frame().state_id == "expense.stats#all"
    s = d.state()
    totals = {}
    for e in s.expenses:
        totals[e.category] = totals.get(e.category, 0) + e.cents
    cats = d.texts("category")
    assert cats == sorted(totals, key=lambda c: -totals[c])[: len(cats)]
    bars = [e.bounds.right - e.bounds.left for e in d.find_all(rid="bar")]
    assert bars == sorted(bars, reverse=True) and bars[0] > 2 * bars[-1]
    d.tap(cats[0], topmost=True)
    assert phone.frame().state_id == "expense.list#filtered"


def test_settings_currency_and_first_day(phone, d):
    d.tap("More options", topmost=True)
    d.tap("Settings", topmost=True)
    d.tap("Currency", topmost=True)
    d.tap("Euro (EUR)", topmost=True)
    assert d.check("currency_is", "EUR")
    d.tap("First day of week", topmost=True)
    d.tap("Saturday", topmost=True)
    assert d.check("first_day_is", "Saturday")
    before = d.state().reminder
    d.tap("Daily reminder", topmost=True)
    assert d.check("reminder_is", not before)
    phone.press_key("back")
    assert all(t.text.endswith(" EUR") for t in d.find_all(rid="total"))


def test_category_total_checker(d):
    s = d.state()
    food = sum(e.cents for e in s.expenses if e.category == "Food")
    assert d.check("category_total_is", "Food", food / 100)
    assert not d.check("category_total_is", "Food", food / 100 + 1)
