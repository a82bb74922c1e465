"""The simulated Tasks app: task CRUD through taps and typing, completion, filters, sort, lists, search."""

from __future__ import annotations

from datetime import date

from openmobile_core.sim.apps.launcher import Launcher
from openmobile_core.sim.apps.tasks import TasksApp
from openmobile_core.sim.phone import Phone
from tests.sim_driver import SimDriver

PKG = "org.tasks"
APP = TasksApp()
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


def _rows(d: SimDriver) -> list[str]:
    """Titles of the task rows on screen, top to bottom."""
    titles = [e for e in d.find_all(rid="title") if e.depth > 2]
    rows = d.find_all(rid="task_row")
    return [t.text for t in titles if any(r.bounds.contains(*t.bounds.center) for r in rows)]


def _template(d: SimDriver) -> str:
    return d.phone.frame().screen.template_id


def test_seeded_tasks_and_long_main_list_scrolls():
    phone = _phone()
    d = SimDriver(phone, PKG)
    s = d.state()
    assert 15 <= len(s.tasks) <= 35 and s.lists == ["Inbox", "Work", "Personal", "Shopping"]
    assert phone.frame().state_id == "tasks.main#my"
    first = _rows(d)
    assert len([t for t in s.tasks if not t.done]) > 12
    phone.swipe(540, 1900, 540, 700)
    assert set(_rows(d)) - set(first)  # scrolling reveals more rows
    assert [t.title for t in s.tasks] != [t.title for t in Phone(1, [Launcher(), APP]).app_state(PKG).tasks]


def test_create_task_with_due_date_priority_and_list():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("Add task")
    assert _template(d) == "tasks.edit"
    d.type_into("task_title", "Buy concert tickets", submit=True)
    d.type_into("task_description", "Two seats, balcony", submit=True)
    d.tap("Due date")
    assert _template(d) == "tasks.due_picker"
    d.tap("Tomorrow")
    d.tap("OK")
    d.tap("Priority")
    d.tap("High")
    d.tap("List")
    d.tap("Personal")
    assert not d.check("task_exists", "Buy concert tickets")
    d.tap("Save")
    assert _template(d) == "tasks.main"
    assert d.check("task_exists", "buy concert tickets")
    assert d.check("task_due_is", "Buy concert tickets", "2026-10-16")
    assert d.check("task_priority_is", "Buy concert tickets", "high")
    assert d.check("task_in_list", "Buy concert tickets", "Personal")
    assert d.check("task_description_contains", "Buy concert tickets", "balcony")
    assert d.check("task_completed_is", "Buy concert tickets", False)


def test_due_picker_wheels_and_clear():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("Add task")
    d.type_into("task_title", "Water the garden", submit=True)
    d.tap("Due date")
    b = d.find_all(rid="day_picker")[0].bounds
    for _ in range(3):
        phone.swipe(b.center[0], b.center[1] + 60, b.center[0], b.center[1] - 60)
    d.tap("OK")
    assert any(e.text == "Sun, Oct 18" for e in d.elements())
    d.tap("Due date")
    d.tap("Clear")
    assert any(e.text == "No due date" for e in d.elements())
    d.tap("Save")
    assert d.check("task_due_is", "Water the garden", None)


def test_checkbox_completes_and_filters_follow():
    phone = _phone()
    d = SimDriver(phone, PKG)
    title = _rows(d)[0]
    box = [e for e in d.elements() if e.class_name == "android.widget.CheckBox"][0]
    assert not box.checked
    phone.tap(*box.bounds.center)
    assert d.check("task_completed_is", title, True)
    assert title not in _rows(d)  # hidden from My Tasks
    d.tap("Completed")
    assert phone.frame().state_id == "tasks.main#completed"
    assert title in _rows(d)
    box = [e for e in d.elements() if e.class_name == "android.widget.CheckBox"][_rows(d).index(title)]
    assert box.checked
    phone.tap(*box.bounds.center)
    assert d.check("task_completed_is", title, False)


def test_today_and_upcoming_filters_and_list_drawer():
    phone = _phone()
    d = SimDriver(phone, PKG)
    s = d.state()
    d.tap("Today")
    assert phone.frame().state_id == "tasks.main#today"
    expected = {t.title for t in s.tasks if not t.done and t.due and t.due <= TODAY}
    assert set(_rows(d)) <= expected and _rows(d)
    d.tap("Upcoming")
    assert all(next(t for t in s.tasks if t.title == r).due > TODAY for r in _rows(d))
    d.tap("Filters and lists")
    assert _template(d) == "tasks.filters"
    d.tap("Work")
    assert phone.frame().state_id == "tasks.main#list"
    assert d.find_all(rid="title")[0].text == "Work"
    assert all(next(t for t in s.tasks if t.title == r).list_name == "Work" for r in _rows(d))
    d.tap("Add task")  # new tasks go to the shown list
    d.type_into("task_title", "Prepare demo", submit=True)
    d.tap("Save")
    assert d.check("task_in_list", "Prepare demo", "Work")


def test_edit_and_delete_task_with_confirmation():
    phone = _phone()
    d = SimDriver(phone, PKG)
    title = _rows(d)[1]
    d.tap(title)
    assert _template(d) == "tasks.edit"
    assert d.find_all(rid="task_title")[0].text == title  # prefilled
    d.type_into("task_title", "Renamed task", submit=True)
    d.tap("Completed")
    d.tap("Save")
    assert d.check("task_absent", title)
    assert d.check("task_completed_is", "Renamed task", True)
    d.tap("Completed")
    d.tap("Renamed task")
    d.tap("Delete task")
    assert _template(d) == "tasks.delete"
    d.tap("CANCEL")
    assert d.check("task_exists", "Renamed task")
    d.tap("Delete task")
    d.tap("DELETE")
    assert d.check("task_absent", "Renamed task")
    assert _template(d) == "tasks.main"


def test_delete_without_confirmation_setting():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("More options")
    d.tap("Settings")
    d.tap("Confirm delete")
    assert not d.state().confirm_delete
    phone.press_key("back")
    title = _rows(d)[0]
    d.tap(title)
    d.tap("Delete task")
    assert _template(d) == "tasks.main" and d.check("task_absent", title)


def test_sort_dialog_orders_rows():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("More options")
    d.tap("Sort")
    assert _template(d) == "tasks.sort"
    d.tap("By title")
    assert d.check("sort_is", "title")
    rows = _rows(d)
    assert rows == sorted(rows, key=str.lower)
    d.tap("More options")
    d.tap("Sort")
    d.tap("By priority")
    s = d.state()
    ranks = [
        ["high", "medium", "low", "none"].index(next(t for t in s.tasks if t.title == r).priority)
        for r in _rows(d)
    ]
    assert ranks == sorted(ranks)


def test_search_filters_tasks():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("Search")
    assert _template(d) == "tasks.search"
    everything = _rows(d)
    d.type_into("search_field", "buy", submit=True)
    hits = _rows(d)
    assert hits and len(hits) < len(everything) + 1
    assert all("buy" in h.lower() for h in hits)
    d.type_into("search_field", "qqqq", submit=True)
    assert phone.frame().state_id == "tasks.search#none"


def test_clear_completed():
    phone = _phone()
    d = SimDriver(phone, PKG)
    assert not d.check("no_completed_tasks")
    open_before = sum(not t.done for t in d.state().tasks)
    d.tap("More options")
    d.tap("Clear completed")
    assert d.check("no_completed_tasks")
    assert d.check("open_task_count_is", open_before)


def test_lists_create_rename_delete():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("More options")
    d.tap("Manage lists")
    assert _template(d) == "tasks.lists"
    d.tap("New list", nth=1)  # the FAB
    assert _template(d) == "tasks.list_name"
    phone.tap(*d.find_all(rid="name")[0].bounds.center)
    phone.type_text("Groceries")
    phone.press_key("enter")
    assert d.check("list_exists", "Groceries")
    assert _template(d) == "tasks.lists"
    work = [t.title for t in d.state().tasks if t.list_name == "Work"]
    d.tap("Work")
    d.type_into("name", "Office", submit=True)
    d.tap("SAVE")
    assert d.check("list_absent", "Work") and d.check("list_exists", "Office")
    assert all(d.check("task_in_list", t, "Office") for t in work)
    d.tap("Office")
    d.tap("DELETE")
    assert _template(d) == "tasks.delete_list"
    d.tap("DELETE")
    assert d.check("list_absent", "Office")
    assert all(d.check("task_absent", t) for t in work)
    d.tap("Inbox")  # the default list cannot be edited
    assert _template(d) == "tasks.lists"


def test_default_priority_and_list_apply_to_new_tasks():
    phone = _phone()
    d = SimDriver(phone, PKG)
    d.tap("More options")
    d.tap("Settings")
    d.tap("Default priority")
    d.tap("Low")
    d.tap("Default list")
    d.tap("Shopping")
    phone.press_key("back")
    d.tap("Add task")
    d.type_into("task_title", "Buy soap", submit=True)
    d.tap("Save")
    assert d.check("task_priority_is", "Buy soap", "low")
    assert d.check("task_in_list", "Buy soap", "Shopping")


def test_same_actions_same_bytes_and_snapshot_restore():
    def run() -> tuple[bytes, str]:
        phone = _phone(seed=4)
        d = SimDriver(phone, PKG)
        d.tap("Add task")
        d.type_into("task_title", "Call the bank", submit=True)
        d.tap("Save")
        d.tap("Upcoming")
        return phone.screenshot(), phone.hierarchy()

    assert run() == run()
    phone = _phone()
    d = SimDriver(phone, PKG)
    token, shot = phone.snapshot(), phone.screenshot()
    box = [e for e in d.elements() if e.class_name == "android.widget.CheckBox"][0]
    phone.tap(*box.bounds.center)
    assert phone.screenshot() != shot
    phone.restore(token)
    assert phone.screenshot() == shot and d.check("no_completed_tasks") is False
