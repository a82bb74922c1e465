"""Markor on the simulated phone: file and folder CRUD through taps and typing, search, sort, settings."""

from __future__ import annotations

import pytest

from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import Phone
from openmobile_core.ui.hierarchy import parse_hierarchy

MARKOR = "net.gsantner.markor"


def _els(phone: Phone):
    return parse_hierarchy(phone.hierarchy())


def _find(phone: Phone, text: str):
    """The topmost (last drawn) element showing ``text``: a dialog's item rather than the list under it."""
    for e in reversed(_els(phone)):
        if e.text == text or e.content_desc == text:
            return e
    raise AssertionError(f"no {text!r} on {phone.frame().state_id}")


def _tap(phone: Phone, text: str) -> None:
    phone.tap(*_find(phone, text).bounds.center)


def _long(phone: Phone, text: str) -> None:
    phone.long_press(*_find(phone, text).bounds.center)


def _field(phone: Phone, rid: str):
    return next(e for e in _els(phone) if e.is_editable and e.resource_id == f"{MARKOR}:id/{rid}")


def _type_into(phone: Phone, rid: str, text: str, *, clear: bool = True) -> None:
    phone.tap(*_field(phone, rid).bounds.center)
    if clear:
        phone.clear_text()
    phone.type_text(text)


def _texts(phone: Phone, rid: str) -> list[str]:
    return [e.text for e in _els(phone) if e.resource_id == f"{MARKOR}:id/{rid}"]


def _check(phone: Phone, name: str, *args) -> bool:
    return Check(MARKOR, name, args)(phone)


def _template(phone: Phone) -> str:
    return phone.frame().screen.template_id


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(MARKOR)
    return p


def test_seeded_tree_is_realistic_and_deterministic():
    s = Phone(seed=0).app_state(MARKOR)
    assert 15 <= len(s.files) <= 40
    assert {"Notes", "Work", "Work/Meetings", "Recipes", "Journal"} <= set(s.folders)
    assert all(f.name.endswith((".md", ".txt")) for f in s.files)
    assert any(f.content.startswith("# ") for f in s.files)
    assert Phone(seed=0).app_state(MARKOR) == s
    assert Phone(seed=1).app_state(MARKOR) != s


def test_browser_lists_folders_first_and_scrolls(phone):
    rows = [e for e in _els(phone) if e.resource_id.endswith(("folder_row", "file_row"))]
    kinds = [e.resource_id.rsplit("/", 1)[1] for e in rows]
    assert kinds[0] == "folder_row" and "file_row" in kinds
    assert kinds == sorted(kinds, key=lambda k: k != "folder_row")  # no folder after a file
    before = _texts(phone, "title")
    phone.swipe(540, 1800, 540, 600)
    after = _texts(phone, "title")
    assert after != before and set(after) - set(before)  # new rows came into view


def test_open_folder_and_navigate_up(phone):
    _tap(phone, "Work")
    assert "Meetings" in _texts(phone, "title")
    _tap(phone, "Meetings")
    names = _texts(phone, "title")
    s = phone.app_state(MARKOR)
    assert sorted(n for n in names if n != "Meetings") == sorted(
        f.name for f in s.files if f.folder == "Work/Meetings"
    )
    _tap(phone, "Navigate up")
    assert "Meetings" in _texts(phone, "title")
    _tap(phone, "Navigate up")
    assert "Markor" in [e.text for e in _els(phone)]


def test_create_txt_file_type_multiline_and_save(phone):
    _tap(phone, "Create new file")
    assert _template(phone) == "markor.new_file"
    _tap(phone, "Plain text (.txt)")
    _type_into(phone, "name", "Packing")
    _tap(phone, "OK")
    assert _template(phone) == "markor.editor"
    assert _check(phone, "file_exists", "Packing.txt")
    assert not _check(phone, "file_exists", "Packing.md")
    s = phone.app_state(MARKOR)
    s.auto_save = False
    _type_into(phone, "content", "Socks")
    phone.press_key("enter")  # multiline: Enter adds a newline, it does not submit
    phone.type_text("Charger")
    assert phone.focused_text() == "Socks\nCharger"
    assert not _check(phone, "file_content_is", "Packing.txt", "Socks\nCharger")  # not saved yet
    phone.press_key("back")  # hide the keyboard
    _tap(phone, "Save")
    assert _check(phone, "file_content_is", "Packing.txt", "Socks\nCharger")
    assert _check(phone, "file_contains", "Packing.txt", "Charger")


def test_auto_save_keeps_edits_on_back_and_off_discards(phone):
    s = phone.app_state(MARKOR)
    s.auto_save = True
    _tap(phone, "todo.md")
    _type_into(phone, "content", "\n- [ ] Water the plants", clear=False)
    phone.press_key("back")
    phone.press_key("back")
    assert _check(phone, "file_contains", "todo.md", "Water the plants")
    s.auto_save = False
    _tap(phone, "todo.md")
    _type_into(phone, "content", "\nThrow away", clear=False)
    phone.press_key("back")
    phone.press_key("back")
    assert not _check(phone, "file_contains", "todo.md", "Throw away")


def test_view_mode_renders_markdown(phone):
    _tap(phone, "todo.md")
    _tap(phone, "View mode")
    assert _template(phone) == "markor.viewer"
    texts = [e.text for e in _els(phone)]
    assert "To do" in texts and "# To do" not in texts
    assert not any(e.is_editable for e in _els(phone))
    _tap(phone, "Edit")
    assert _template(phone) == "markor.editor"


def test_rename_file_via_long_press_menu(phone):
    _long(phone, "Ideas.md")
    assert _template(phone) == "markor.file_menu"
    items = [e.text for e in _els(phone) if e.class_name == "android.widget.TextView" and e.clickable]
    assert items == ["Rename", "Delete", "Move", "Share"]
    _tap(phone, "Rename")
    assert _field(phone, "name").text == "Ideas.md"  # prefilled
    _type_into(phone, "name", "Side projects.md")
    _tap(phone, "OK")
    assert _check(phone, "file_exists", "Side projects.md")
    assert _check(phone, "file_absent", "Ideas.md")
    assert "Side projects.md" in _texts(phone, "title")


def test_rename_to_existing_name_is_refused(phone):
    _long(phone, "Ideas.md")
    _tap(phone, "Rename")
    _type_into(phone, "name", "todo.md")
    _tap(phone, "OK")
    assert _template(phone) == "markor.rename"
    assert "todo.md already exists" in [e.text for e in _els(phone)]
    assert _check(phone, "file_exists", "Ideas.md")


def test_delete_file_with_confirmation(phone):
    _long(phone, "todo.md")
    _tap(phone, "Delete")
    assert _template(phone) == "markor.delete"
    _tap(phone, "CANCEL")
    assert _check(phone, "file_exists", "todo.md")
    _long(phone, "todo.md")
    _tap(phone, "Delete")
    _tap(phone, "DELETE")
    assert _check(phone, "file_absent", "todo.md")
    assert _template(phone) == "markor.main"
    assert "todo.md" not in _texts(phone, "title")


def test_delete_folder_removes_its_files(phone):
    n_before = len(phone.app_state(MARKOR).files)
    inside = [f for f in phone.app_state(MARKOR).files if f.folder.startswith("Work")]
    _long(phone, "Work")
    _tap(phone, "Delete")
    _tap(phone, "DELETE")
    assert _check(phone, "folder_absent", "Work") and _check(phone, "folder_absent", "Work/Meetings")
    assert len(phone.app_state(MARKOR).files) == n_before - len(inside)


def test_move_file_to_folder(phone):
    _long(phone, "todo.md")
    _tap(phone, "Move")
    assert _template(phone) == "markor.move"
    _tap(phone, "Recipes")
    assert _check(phone, "file_in_folder", "todo.md", "Recipes")
    assert _check(phone, "file_exists", "Recipes/todo.md")
    assert "todo.md" not in _texts(phone, "title")


def test_create_folder_from_menu_and_rename_it(phone):
    _tap(phone, "More options")
    _tap(phone, "New folder")
    _type_into(phone, "name", "Finance")
    phone.press_key("enter")  # single-line field: Enter submits
    assert _check(phone, "folder_exists", "Finance")
    _tap(phone, "Finance")
    assert "This folder is empty" in [e.text for e in _els(phone)]
    assert phone.frame().state_id == "markor.main#empty"
    _tap(phone, "Create new file")
    _type_into(phone, "name", "Budget")
    _tap(phone, "OK")
    assert _check(phone, "file_exists", "Finance/Budget.md")
    phone.press_key("back")
    _tap(phone, "Navigate up")
    _long(phone, "Finance")
    _tap(phone, "Rename")
    _type_into(phone, "name", "Money")
    _tap(phone, "OK")
    assert _check(phone, "folder_exists", "Money") and _check(phone, "folder_absent", "Finance")
    assert _check(phone, "file_exists", "Money/Budget.md")


def test_search_filters_by_name(phone):
    _tap(phone, "Search")
    _type_into(phone, "query", "bread")
    hits = _texts(phone, "title")[1:]  # after the app bar's title
    assert hits and all("bread" in h.lower() for h in hits)
    phone.clear_text()
    phone.type_text("zzzz")
    assert "No matching files" in [e.text for e in _els(phone)]
    assert phone.frame().state_id.startswith("markor.search#none")
    phone.press_key("back")
    _tap(phone, "Clear search")
    assert _field(phone, "query").text == "" and phone.frame().state_id == "markor.search"


def test_sort_by_date_orders_files(phone):
    _tap(phone, "More options")
    _tap(phone, "Sort by")
    _tap(phone, "Date modified (newest first)")
    assert _check(phone, "sort_is", "date")
    s = phone.app_state(MARKOR)
    top = sorted((f for f in s.files if f.folder == ""), key=lambda f: f.modified, reverse=True)
    shown = [t for t in _texts(phone, "title") if t.endswith((".md", ".txt"))]
    assert shown == [f.name for f in top][: len(shown)]


def test_settings_switches_and_default_extension(phone):
    _tap(phone, "More options")
    _tap(phone, "Settings")
    before = phone.app_state(MARKOR).line_numbers
    _tap(phone, "Show line numbers")
    assert _check(phone, "line_numbers_is", not before)
    _tap(phone, "Auto-save")
    assert _check(phone, "auto_save_is", False)
    _tap(phone, "Default file extension")
    _tap(phone, ".txt (Plain text)")
    assert _check(phone, "default_ext_is", ".txt")
    phone.press_key("back")
    _tap(phone, "Create new file")
    radios = {e.text: e.checked for e in _els(phone) if e.checkable}
    assert radios == {"Markdown (.md)": False, "Plain text (.txt)": True}


def test_line_numbers_gutter_follows_setting(phone):
    phone.app_state(MARKOR).line_numbers = True
    _tap(phone, "todo.md")
    gutter = _texts(phone, "line_numbers")
    lines = next(f for f in phone.app_state(MARKOR).files if f.path == "todo.md").content.count("\n") + 1
    assert gutter == ["\n".join(str(i) for i in range(1, lines + 1))]
    assert phone.frame().state_id == "markor.editor#lines"
    phone.press_key("back")
    phone.app_state(MARKOR).line_numbers = False
    _tap(phone, "todo.md")
    assert not _texts(phone, "line_numbers")
