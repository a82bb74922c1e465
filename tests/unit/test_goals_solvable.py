"""The offline generator's goals are satisfiable and not trivial: for two or more task intents per app, a
scripted solver (driving a fresh ``Phone(seed)`` through its screens, as a person would) reaches a state
where every check holds — and, for questions, reads the expected answer off the screen — while the
untouched phone does not satisfy the goal."""

from __future__ import annotations

import random
from collections.abc import Callable

import pytest

from openmobile_core.llm.offline.recipes import MODULES, Draft, RecipeCtx, goal_of, recipes_for
from openmobile_core.sim import theme as T
from openmobile_core.sim.checks import holds
from openmobile_core.sim.phone import Phone
from openmobile_core.synthesis.goals import validate_goal
from tests.sim_driver import SimDriver

Solver = Callable[[SimDriver, Draft], str | None]  # returns the answer it read, for questions


def draft_for(app: str, intent: str, seed: int, draw: int = 0) -> Draft:
    recipe = next(r for r in recipes_for(app) if r.intent == intent)
    phone = Phone(seed=seed)
    draft = recipe.compose(RecipeCtx(app, app, phone.app_state(app), phone.now().date(), random.Random(draw)))
    assert draft is not None, f"{intent} composed nothing for seed {seed}"
    return draft


def scroll_to(d: SimDriver, label: str | None = None, *, tries: int = 15, **kw) -> None:
    """Scroll the content down until an element matching ``label``/``kw`` is on screen."""
    for _ in range(tries):
        hit = d.find(label, **kw)
        if hit is not None and T.CONTENT_TOP <= hit.bounds.center[1] <= T.CONTENT_BOTTOM - 40:
            return
        d.phone.swipe(540, 1700, 540, 1000)
    d.get(label, **kw)  # fails naming the screen


def arg(draft: Draft, name: str, i: int = 0):
    return next(a for n, a in draft.checks if n == name)[i]


# -- solvers: one short script per intent ------------------------------------------------------------
def contacts_create(d: SimDriver, t: Draft) -> None:
    name, phone = arg(t, "contact_exists"), arg(t, "contact_exists", 1)
    first, last = name.split(" ", 1)
    d.tap("Create contact")
    d.type_into("first", first)
    d.type_into("last", last)
    d.type_into("phone", phone)
    d.type_into("email", arg(t, "contact_email_is", 1))
    d.type_into("company", arg(t, "contact_company_is", 1))
    d.phone.press_key("back")
    d.tap("Save")


def _open_contact(d: SimDriver, name: str) -> None:
    d.tap("Search contacts")
    d.type_into("query", name)
    d.phone.press_key("back")
    d.tap(name, rid="title")


def contacts_delete(d: SimDriver, t: Draft) -> None:
    _open_contact(d, arg(t, "contact_absent"))
    d.tap("More options")
    d.tap("Delete")
    d.tap("DELETE")


def contacts_ask_phone(d: SimDriver, t: Draft) -> str:
    name = t.task.split("'")[1]
    _open_contact(d, name)
    numbers = [e.text for e in d.elements() if sum(ch.isdigit() for ch in e.text) >= 7 and "@" not in e.text]
    return numbers[0]


def clock_new_alarm(d: SimDriver, t: Draft) -> None:
    hour, minute = arg(t, "alarm_exists"), arg(t, "alarm_exists", 1)
    d.tap("Add alarm")
    d.tap("Switch to text input mode")
    d.type_into("input_hour", str(hour % 12 or 12))
    d.type_into("input_minute", f"{minute:02d}")
    d.phone.press_key("back")
    d.tap("PM" if hour >= 12 else "AM")
    d.tap("OK")
    d.tap("Label", rid="title")
    d.type_into("label", arg(t, "alarm_label_is", 2))
    d.phone.press_key("enter")
    names = dict(zip(["Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun"], T.WEEKDAY_NAMES, strict=False))
    for day in arg(t, "alarm_repeats_on", 2):
        d.tap(names[day] if names[day] != day else day)


def clock_add_cities(d: SimDriver, t: Draft) -> None:
    d.tap("Clock", rid="tab")
    for _name, args in t.checks:
        d.tap("Add city")
        d.type_into("query", args[0])
        d.phone.press_key("back")
        d.tap(args[0], rid="title")


def clock_remove_city(d: SimDriver, t: Draft) -> None:
    d.tap("Clock", rid="tab")
    city = arg(t, "world_clock_absent")
    scroll_to(d, city)
    d.tap(city)
    d.tap("REMOVE")


def settings_pair(d: SimDriver, t: Draft) -> None:
    d.tap("Connected devices")
    if not d.state().bluetooth:
        d.tap("Use Bluetooth", rid="title")
    d.tap("Pair new device")
    scroll_to(d, arg(t, "paired_with"))
    d.tap(arg(t, "paired_with"))


def settings_rename(d: SimDriver, t: Draft) -> None:
    d.tap("About phone")
    d.tap("Device name")
    d.tap(editable=True)
    d.phone.clear_text()
    d.phone.type_text(arg(t, "device_name_is"))
    d.phone.press_key("enter")


def _search_event(d: SimDriver, title: str) -> None:
    d.tap("Search")
    d.type_into("search_field", title, submit=True)
    d.tap(title, rid="title")


def calendar_delete(d: SimDriver, t: Draft) -> None:
    _search_event(d, arg(t, "event_absent"))
    d.tap("Delete")
    d.tap("DELETE")


def calendar_ask_time(d: SimDriver, t: Draft) -> str:
    from datetime import datetime

    title = t.task.split("'")[1]
    d.tap("Search")
    d.type_into("search_field", title, submit=True)
    row = d.get(title, rid="title")
    summary = next(e.text for e in d.find_all(rid="summary") if e.bounds.top > row.bounds.top)
    text = summary.replace(" · ", " ")
    fmt = "%a, %b %d, %Y %I:%M %p" if text.endswith(("AM", "PM")) else "%a, %b %d, %Y %H:%M"
    when = datetime.strptime(text, fmt)
    return f"{when.strftime('%B')} {when.day}, {when.year}, {when.hour % 12 or 12}:{when.minute:02d} " + (
        "AM" if when.hour < 12 else "PM"
    )


def _search_task(d: SimDriver, title: str) -> None:
    d.tap("Search")
    d.type_into("search_field", title, submit=True)
    d.tap(title, rid="title")


def tasks_delete(d: SimDriver, t: Draft) -> None:
    _search_task(d, arg(t, "task_absent"))
    d.tap("Delete task")
    if d.find("DELETE") is not None:
        d.tap("DELETE")


def tasks_complete(d: SimDriver, t: Draft) -> None:
    for _, (title, _done) in t.checks:
        _search_task(d, title)
        d.tap("Completed")
        d.tap("Save")
        while d.template() != "tasks.main":
            d.phone.press_key("back")


def _markor_open_folder(d: SimDriver, folder: str) -> None:
    for part in [p for p in folder.split("/") if p]:
        scroll_to(d, part, rid="title")
        d.tap(part, rid="title")


def markor_delete(d: SimDriver, t: Draft) -> None:
    folder, _, name = arg(t, "file_absent").rpartition("/")
    _markor_open_folder(d, folder)
    scroll_to(d, name, rid="title")
    d.long_press(name, rid="title")
    d.tap("Delete", topmost=True)
    d.tap("DELETE", topmost=True)


def markor_rename(d: SimDriver, t: Draft) -> None:
    folder, _, name = arg(t, "file_absent").rpartition("/")
    new = arg(t, "file_exists").rpartition("/")[2]
    _markor_open_folder(d, folder)
    scroll_to(d, name, rid="title")
    d.long_press(name, rid="title")
    d.tap("Rename", topmost=True)
    d.type_into("name", new)
    d.tap("OK", topmost=True)


def expense_delete(d: SimDriver, t: Draft) -> None:
    name = arg(t, "expense_absent")
    d.tap("See all expenses", topmost=True)
    scroll_to(d, name)
    d.tap(name, topmost=True)
    d.tap("Delete", topmost=True)
    d.tap("DELETE", topmost=True)


def expense_add(d: SimDriver, t: Draft) -> None:
    name, amount, category = (arg(t, "expense_exists", i) for i in range(3))
    d.tap("Add expense", topmost=True)
    d.type_into("name", name, submit=True)
    d.type_into("amount", f"{amount:.2f}", submit=True)
    d.tap("Category", topmost=True)
    d.tap(category, topmost=True)
    d.type_into("note", arg(t, "expense_note_contains", 1), submit=True)
    d.tap("Save", topmost=True)


def sms_archive(d: SimDriver, t: Draft) -> None:
    name = arg(t, "thread_archived")
    scroll_to(d, text=name)
    d.long_press(text=name)
    d.tap(text="Archive")


def sms_delete(d: SimDriver, t: Draft) -> None:
    name = arg(t, "thread_absent")
    thread = next(x for x in d.state().threads if x.name == name)
    if thread.archived:
        d.tap(desc="More options")
        d.tap(text="Archived conversations")
    scroll_to(d, text=name)
    d.tap(text=name)
    d.tap(desc="More options")
    d.tap(text="Delete conversation")
    d.tap(text="DELETE")


SOLVERS: dict[tuple[str, str], Solver] = {
    ("com.google.android.contacts", "contacts.create"): contacts_create,
    ("com.google.android.contacts", "contacts.delete"): contacts_delete,
    ("com.google.android.contacts", "contacts.ask_phone"): contacts_ask_phone,
    ("com.google.android.deskclock", "clock.new_alarm"): clock_new_alarm,
    ("com.google.android.deskclock", "clock.add_cities"): clock_add_cities,
    ("com.google.android.deskclock", "clock.remove_city"): clock_remove_city,
    ("com.android.settings", "settings.pair_bluetooth"): settings_pair,
    ("com.android.settings", "settings.rename_device"): settings_rename,
    ("com.simplemobiletools.calendar.pro", "calendar.delete"): calendar_delete,
    ("com.simplemobiletools.calendar.pro", "calendar.ask_time"): calendar_ask_time,
    ("org.tasks", "tasks.delete"): tasks_delete,
    ("org.tasks", "tasks.complete"): tasks_complete,
    ("net.gsantner.markor", "markor.delete"): markor_delete,
    ("net.gsantner.markor", "markor.rename"): markor_rename,
    ("com.arduia.expense", "expense.delete"): expense_delete,
    ("com.arduia.expense", "expense.add"): expense_add,
    ("com.simplemobiletools.smsmessenger", "sms.archive"): sms_archive,
    ("com.simplemobiletools.smsmessenger", "sms.delete"): sms_delete,
}


@pytest.mark.parametrize(
    ("app", "intent"), sorted(SOLVERS), ids=lambda v: v if "." in v and "/" not in v else ""
)
@pytest.mark.parametrize("seed", [0, 7, 23])
def test_offline_goal_is_reached_by_a_scripted_solver_and_not_by_the_untouched_phone(app, intent, seed):
    t = draft_for(app, intent, seed, draw=seed)
    goal = validate_goal(goal_of(app, t), app=app, seed=seed)
    assert goal.status == "valid", goal.reason
    untouched = Phone(seed=seed)
    if goal.checks and goal.answer is None:
        assert not all(holds(app, c.name, c.args, untouched) for c in goal.checks)
    phone = Phone(seed=seed)
    phone.launch(app)
    answer = SOLVERS[(app, intent)](SimDriver(phone, app), t)
    failing = [c.name for c in goal.checks if not holds(app, c.name, c.args, phone)]
    assert not failing, f"{t.task!r}: checks still failing after the script: {failing}"
    if goal.answer is not None:
        assert answer == goal.answer


def test_every_app_has_at_least_two_scripted_intents():
    per_app: dict[str, set[str]] = {}
    for app, intent in SOLVERS:
        per_app.setdefault(app, set()).add(intent)
    assert set(per_app) == set(MODULES) and all(len(v) >= 2 for v in per_app.values())
