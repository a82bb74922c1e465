"""The simulated Tasks app: task CRUD through taps and typing, completion, filters, sort, lists, search."""

from __future__ import annotations

from datetime import date

from openmobile_core.sim.apps.launcher import Launcher
from openmobile_core.sim.apps.tasks import TasksApp
from openmobile_core.sim.phone import Phone
from openmobile_core.ui.hierarchy import parse_hierarchy

PKG = "org.tasks"
APP = TasksApp()
CHECK = APP.checkers()
TODAY = date(2026, 10, 15)


def _phone(seed: int = 0, **settings) -> Phone:
    phone = Phone(seed=seed, apps=[Launcher(), APP])
    s = phone.app_state(PKG)
    s.show_completed = False
    s.sort = "due"
    for k, v in settings.items():
        setattr(s, k, v)
    phone.launch(PKG)
    return phone


def _els(phone: Phone):
    return parse_hierarchy(phone.hierarchy())


def _tap(phone: Phone, text: str, nth: int = 0) -> None:
    hits = [e for e in _els(phone) if e.text == text or e.content_desc == text]
    assert len(hits) > nth, f"no {text!r} on {phone.frame().state_id}"
    phone.tap(*hits[nth].bounds.center)


def _rid(phone: Phone, name: str):
    return [e for e in _els(phone) if e.resource_id == f"{PKG}:id/{name}"]


def _rows(phone: Phone) -> list[str]:
    """Titles of the task rows on screen, top to bottom."""
    titles = [e for e in _els(phone) if e.resource_id == f"{PKG}:id/title" and e.depth > 2]
    rows = _rid(phone, "task_row")
    return [t.text for t in titles if any(r.bounds.contains(*t.bounds.center) for r in rows)]


def _type(phone: Phone, field: str, text: str) -> None:
    phone.tap(*_rid(phone, field)[0].bounds.center)
    phone.clear_text()
    phone.type_text(text)
    phone.press_key("back")


def _check(phone: Phone, name: str, *args) -> bool:
    return CHECK[name](phone.app_state(PKG), *args)


def _template(phone: Phone) -> str:
    return phone.frame().screen.template_id


def test_seeded_tasks_and_long_main_list_scrolls():
    phone = _phone()
    s = phone.app_state(PKG)
    assert 15 <= len(s.tasks) <= 35 and s.lists == ["Inbox", "Work", "Personal", "Shopping"]
    assert phone.frame().state_id == "tasks.main#my"
    first = _rows(phone)
    assert len([t for t in s.tasks if not t.done]) > 12
    phone.swipe(540, 1900, 540, 700)
    assert set(_rows(phone)) - set(first)  # scrolling reveals more rows
    assert [t.title for t in s.tasks] != [t.title for t in Phone(1, [Launcher(), APP]).app_state(PKG).tasks]


def test_create_task_with_due_date_priority_and_list():
    phone = _phone()
    _tap(phone, "Add task")
    assert _template(phone) == "tasks.edit"
    _type(phone, "task_title", "Buy concert tickets")
    _type(phone, "task_description", "Two seats, balcony")
    _tap(phone, "Due date")
    assert _template(phone) == "tasks.due_picker"
    _tap(phone, "Tomorrow")
    _tap(phone, "OK")
    _tap(phone, "Priority")
    _tap(phone, "High")
    _tap(phone, "List")
    _tap(phone, "Personal")
    assert not _check(phone, "task_exists", "Buy concert tickets")
    _tap(phone, "Save")
    assert _template(phone) == "tasks.main"
    assert _check(phone, "task_exists", "buy concert tickets")
    assert _check(phone, "task_due_is", "Buy concert tickets", "2026-10-16")
    assert _check(phone, "task_priority_is", "Buy concert tickets", "high")
    assert _check(phone, "task_in_list", "Buy concert tickets", "Personal")
    assert _check(phone, "task_description_contains", "Buy concert tickets", "balcony")
    assert _check(phone, "task_completed_is", "Buy concert tickets", False)


def test_due_picker_wheels_and_clear():
    phone = _phone()
    _tap(phone, "Add task")
    _type(phone, "task_title", "Water the garden")
    _tap(phone, "Due date")
    b = _rid(phone, "day_picker")[0].bounds
    for _ in range(3):
        phone.swipe(b.center[0], b.center[1] + 60, b.center[0], b.center[1] - 60)
    _tap(phone, "OK")
    assert any(e.text == "Sun, Oct 18" for e in _els(phone))
    _tap(phone, "Due date")
    _tap(phone, "Clear")
    assert any(e.text == "No due date" for e in _els(phone))
    _tap(phone, "Save")
    assert _check(phone, "task_due_is", "Water the garden", None)


def test_checkbox_completes_and_filters_follow():
    phone = _phone()
    title = _rows(phone)[0]
    box = [e for e in _els(phone) if e.class_name == "android.widget.CheckBox"][0]
    assert not box.checked
    phone.tap(*box.bounds.center)
    assert _check(phone, "task_completed_is", title, True)
    assert title not in _rows(phone)  # hidden from My Tasks
    _tap(phone, "Completed")
    assert phone.frame().state_id == "tasks.main#completed"
    assert title in _rows(phone)
    box = [e for e in _els(phone) if e.class_name == "android.widget.CheckBox"][_rows(phone).index(title)]
    assert box.checked
    phone.tap(*box.bounds.center)
    assert _check(phone, "task_completed_is", title, False)


def test_today_and_upcoming_filters_and_list_drawer():
    phone = _phone()
    s = phone.app_state(PKG)
    _tap(phone, "Today")
    assert phone.frame().state_id == "tasks.main#today"
    expected = {t.title for t in s.tasks if not t.done and t.due and t.due <= TODAY}
    assert set(_rows(phone)) <= expected and _rows(phone)
    _tap(phone, "Upcoming")
    assert all(next(t for t in s.tasks if t.title == r).due > TODAY for r in _rows(phone))
    _tap(phone, "Filters and lists")
    assert _template(phone) == "tasks.filters"
    _tap(phone, "Work")
    assert phone.frame().state_id == "tasks.main#list"
    assert _rid(phone, "title")[0].text == "Work"
    assert all(next(t for t in s.tasks if t.title == r).list_name == "Work" for r in _rows(phone))
    _tap(phone, "Add task")  # new tasks go to the shown list
    _type(phone, "task_title", "Prepare demo")
    _tap(phone, "Save")
    assert _check(phone, "task_in_list", "Prepare demo", "Work")


def test_edit_and_delete_task_with_confirmation():
    phone = _phone()
    title = _rows(phone)[1]
    _tap(phone, title)
    assert _template(phone) == "tasks.edit"
    assert _rid(phone, "task_title")[0].text == title  # prefilled
    _type(phone, "task_title", "Renamed task")
    _tap(phone, "Completed")
    _tap(phone, "Save")
    assert _check(phone, "task_absent", title)
    assert _check(phone, "task_completed_is", "Renamed task", True)
    _tap(phone, "Completed")
    _tap(phone, "Renamed task")
    _tap(phone, "Delete task")
    assert _template(phone) == "tasks.delete"
    _tap(phone, "CANCEL")
    assert _check(phone, "task_exists", "Renamed task")
    _tap(phone, "Delete task")
    _tap(phone, "DELETE")
    assert _check(phone, "task_absent", "Renamed task")
    assert _template(phone) == "tasks.main"


def test_delete_without_confirmation_setting():
    phone = _phone()
    _tap(phone, "More options")
    _tap(phone, "Settings")
    _tap(phone, "Confirm delete")
    assert not phone.app_state(PKG).confirm_delete
    phone.press_key("back")
    title = _rows(phone)[0]
    _tap(phone, title)
    _tap(phone, "Delete task")
    assert _template(phone) == "tasks.main" and _check(phone, "task_absent", title)


def test_sort_dialog_orders_rows():
    phone = _phone()
    _tap(phone, "More options")
    _tap(phone, "Sort")
    assert _template(phone) == "tasks.sort"
    _tap(phone, "By title")
    assert _check(phone, "sort_is", "title")
    rows = _rows(phone)
    assert rows == sorted(rows, key=str.lower)
    _tap(phone, "More options")
    _tap(phone, "Sort")
    _tap(phone, "By priority")
    s = phone.app_state(PKG)
    ranks = [
        ["high", "medium", "low", "none"].index(next(t for t in s.tasks if t.title == r).priority)
        for r in _rows(phone)
    ]
    assert ranks == sorted(ranks)


def test_search_filters_tasks():
    phone = _phone()
    _tap(phone, "Search")
    assert _template(phone) == "tasks.search"
    everything = _rows(phone)
    _type(phone, "search_field", "buy")
    hits = _rows(phone)
    assert hits and len(hits) < len(everything) + 1
    assert all("buy" in h.lower() for h in hits)
    _type(phone, "search_field", "qqqq")
    assert phone.frame().state_id == "tasks.search#none"


def test_clear_completed():
    phone = _phone()
    assert not _check(phone, "no_completed_tasks")
    open_before = sum(not t.done for t in phone.app_state(PKG).tasks)
    _tap(phone, "More options")
    _tap(phone, "Clear completed")
    assert _check(phone, "no_completed_tasks")
    assert _check(phone, "open_task_count_is", open_before)


def test_lists_create_rename_delete():
    phone = _phone()
    _tap(phone, "More options")
    _tap(phone, "Manage lists")
    assert _template(phone) == "tasks.lists"
    _tap(phone, "New list", 1)  # the FAB
    assert _template(phone) == "tasks.list_name"
    phone.tap(*_rid(phone, "name")[0].bounds.center)
    phone.type_text("Groceries")
    phone.press_key("enter")
    assert _check(phone, "list_exists", "Groceries")
    assert _template(phone) == "tasks.lists"
    work = [t.title for t in phone.app_state(PKG).tasks if t.list_name == "Work"]
    _tap(phone, "Work")
    _type(phone, "name", "Office")
    _tap(phone, "SAVE")
    assert _check(phone, "list_absent", "Work") and _check(phone, "list_exists", "Office")
    assert all(_check(phone, "task_in_list", t, "Office") for t in work)
    _tap(phone, "Office")
    _tap(phone, "DELETE")
    assert _template(phone) == "tasks.delete_list"
    _tap(phone, "DELETE")
    assert _check(phone, "list_absent", "Office")
    assert all(_check(phone, "task_absent", t) for t in work)
    _tap(phone, "Inbox")  # the default list cannot be edited
    assert _template(phone) == "tasks.lists"


def test_default_priority_and_list_apply_to_new_tasks():
    phone = _phone()
    _tap(phone, "More options")
    _tap(phone, "Settings")
    _tap(phone, "Default priority")
    _tap(phone, "Low")
    _tap(phone, "Default list")
    _tap(phone, "Shopping")
    phone.press_key("back")
    _tap(phone, "Add task")
    _type(phone, "task_title", "Buy soap")
    _tap(phone, "Save")
    assert _check(phone, "task_priority_is", "Buy soap", "low")
    assert _check(phone, "task_in_list", "Buy soap", "Shopping")


def test_same_actions_same_bytes_and_snapshot_restore():
    def run() -> tuple[bytes, str]:
        phone = _phone(seed=4)
        _tap(phone, "Add task")
        _type(phone, "task_title", "Call the bank")
        _tap(phone, "Save")
        _tap(phone, "Upcoming")
        return phone.screenshot(), phone.hierarchy()

    assert run() == run()
    phone = _phone()
    token, shot = phone.snapshot(), phone.screenshot()
    box = [e for e in _els(phone) if e.class_name == "android.widget.CheckBox"][0]
    phone.tap(*box.bounds.center)
    assert phone.screenshot() != shot
    phone.restore(token)
    assert phone.screenshot() == shot and _check(phone, "no_completed_tasks") is False
