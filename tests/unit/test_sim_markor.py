"""Markor on the simulated phone: file and folder CRUD through taps and typing, search, sort, settings."""

from __future__ import annotations

from openmobile_core.sim.phone import Phone
from tests.sim_driver import SimDriver, app_fixtures

MARKOR = "net.gsantner.markor"


def _template(d: SimDriver) -> str:
    return d.phone.frame().screen.template_id


phone, d = app_fixtures(MARKOR)


def test_seeded_tree_is_realistic_and_deterministic():
    s = Phone(seed=0).app_state(MARKOR)
    assert 15 <= len(s.files) <= 40
    assert {"Notes", "Work", "Work/Meetings", "Recipes", "Journal"} <= set(s.folders)
    assert all(f.name.endswith((".md", ".txt")) for f in s.files)
    assert any(f.content.startswith("# ") for f in s.files)
    assert Phone(seed=0).app_state(MARKOR) == s
    assert Phone(seed=1).app_state(MARKOR) != s


def test_browser_lists_folders_first_and_scrolls(phone, d):
    rows = [e for e in d.elements() if e.resource_id.endswith(("folder_row", "file_row"))]
    kinds = [e.resource_id.rsplit("/", 1)[1] for e in rows]
    assert kinds[0] == "folder_row" and "file_row" in kinds
    assert kinds == sorted(kinds, key=lambda k: k != "folder_row")  # no folder after a file
    before = d.texts("title")
    phone.swipe(540, 1800, 540, 600)
    after = d.texts("title")
    assert after != before and set(after) - set(before)  # new rows came into view


def test_open_folder_and_navigate_up(d):
    d.tap("Work", topmost=True)
    assert "Meetings" in d.texts("title")
    d.tap("Meetings", topmost=True)
    names = d.texts("title")
    s = d.state()
    assert sorted(n for n in names if n != "Meetings") == sorted(
        f.name for f in s.files if f.folder == "Work/Meetings"
    )
    d.tap("Navigate up", topmost=True)
    assert "Meetings" in d.texts("title")
    d.tap("Navigate up", topmost=True)
    assert "Markor" in [e.text for e in d.elements()]


def test_create_txt_file_type_multiline_and_save(phone, d):
    d.tap("Create new file", topmost=True)
    assert _template(d) == "markor.new_file"
    d.tap("Plain text (.txt)", topmost=True)
    d.type_into("name", "Packing")
    d.tap("OK", topmost=True)
    assert _template(d) == "markor.editor"
    assert d.check("file_exists", "Packing.txt")
    assert not d.check("file_exists", "Packing.md")
    s = d.state()
    s.auto_save = False
    d.type_into("content", "Socks")
    phone.press_key("enter")  # multiline: Enter adds a newline, it does not submit
    phone.type_text("Charger")
    assert phone.focused_text() == "Socks\nCharger"
    assert not d.check("file_content_is", "Packing.txt", "Socks\nCharger")  # not saved yet
    phone.press_key("back")  # hide the keyboard
    d.tap("Save", topmost=True)
    assert d.check("file_content_is", "Packing.txt", "Socks\nCharger")
    assert d.check("file_contains", "Packing.txt", "Charger")


def test_auto_save_keeps_edits_on_back_and_off_discards(phone, d):
    s = d.state()
    s.auto_save = True
    d.tap("todo.md", topmost=True)
    d.type_into("content", "\n- [ ] Water the plants", clear=False)
    phone.press_key("back")
    phone.press_key("back")
    assert d.check("file_contains", "todo.md", "Water the plants")
    s.auto_save = False
    d.tap("todo.md", topmost=True)
    d.type_into("content", "\nThrow away", clear=False)
    phone.press_key("back")
    phone.press_key("back")
    assert not d.check("file_contains", "todo.md", "Throw away")


def test_view_mode_renders_markdown(d):
    d.tap("todo.md", topmost=True)
    d.tap("View mode", topmost=True)
    assert _template(d) == "markor.viewer"
    texts = [e.text for e in d.elements()]
    assert "To do" in texts and "# To do" not in texts
    assert not any(e.is_editable for e in d.elements())
    d.tap("Edit", topmost=True)
    assert _template(d) == "markor.editor"


def test_rename_file_via_long_press_menu(d):
    d.long_press("Ideas.md", topmost=True)
    assert _template(d) == "markor.file_menu"
    items = [e.text for e in d.elements() if e.class_name == "android.widget.TextView" and e.clickable]
    assert items == ["Rename", "Delete", "Move", "Share"]
    d.tap("Rename", topmost=True)
    assert d.get(rid="name", editable=True).text == "Ideas.md"  # prefilled
    d.type_into("name", "Side projects.md")
    d.tap("OK", topmost=True)
    assert d.check("file_exists", "Side projects.md")
    assert d.check("file_absent", "Ideas.md")
    assert "Side projects.md" in d.texts("title")


def test_rename_to_existing_name_is_refused(d):
    d.long_press("Ideas.md", topmost=True)
    d.tap("Rename", topmost=True)
    d.type_into("name", "todo.md")
    d.tap("OK", topmost=True)
    assert _template(d) == "markor.rename"
    assert "todo.md already exists" in [e.text for e in d.elements()]
    assert d.check("file_exists", "Ideas.md")


def test_delete_file_with_confirmation(d):
    d.long_press("todo.md", topmost=True)
    d.tap("Delete", topmost=True)
    assert _template(d) == "markor.delete"
    d.tap("CANCEL", topmost=True)
    assert d.check("file_exists", "todo.md")
    d.long_press("todo.md", topmost=True)
    d.tap("Delete", topmost=True)
    d.tap("DELETE", topmost=True)
    assert d.check("file_absent", "todo.md")
    assert _template(d) == "markor.main"
    assert "todo.md" not in d.texts("title")


def test_delete_folder_removes_its_files(d):
    n_before = len(d.state().files)
    inside = [f for f in d.state().files if f.folder.startswith("Work")]
    d.long_press("Work", topmost=True)
    d.tap("Delete", topmost=True)
    d.tap("DELETE", topmost=True)
    assert d.check("folder_absent", "Work") and d.check("folder_absent", "Work/Meetings")
    assert len(d.state().files) == n_before - len(inside)


def test_move_file_to_folder(d):
    d.long_press("todo.md", topmost=True)
    d.tap("Move", topmost=True)
    assert _template(d) == "markor.move"
    d.tap("Recipes", topmost=True)
    assert d.check("file_in_folder", "todo.md", "Recipes")
    assert d.check("file_exists", "Recipes/todo.md")
    assert "todo.md" not in d.texts("title")


def test_create_folder_from_menu_and_rename_it(phone, d):
    d.tap("More options", topmost=True)
    d.tap("New folder", topmost=True)
    d.type_into("name", "Finance")
    phone.press_key("enter")  # single-line field: Enter submits
    assert d.check("folder_exists", "Finance")
    d.tap("Finance", topmost=True)
    assert "This folder is empty" in [e.text for e in d.elements()]
    assert phone.frame().state_id == "markor.main#empty"
    d.tap("Create new file", topmost=True)
    d.type_into("name", "Budget")
    d.tap("OK", topmost=True)
    assert d.check("file_exists", "Finance/Budget.md")
    phone.press_key("back")
    d.tap("Navigate up", topmost=True)
    d.long_press("Finance", topmost=True)
    d.tap("Rename", topmost=True)
    d.type_into("name", "Money")
    d.tap("OK", topmost=True)
    assert d.check("folder_exists", "Money") and d.check("folder_absent", "Finance")
    assert d.check("file_exists", "Money/Budget.md")


def test_search_filters_by_name(phone, d):
    d.tap("Search", topmost=True)
    d.type_into("query", "bread")
    hits = d.texts("title")[1:]  # after the app bar's title
    assert hits and all("bread" in h.lower() for h in hits)
    phone.clear_text()
    phone.type_text("zzzz")
    assert "No matching files" in [e.text for e in d.elements()]
    assert phone.frame().state_id.startswith("markor.search#none")
    phone.press_key("back")
    d.tap("Clear search", topmost=True)
    assert d.get(rid="query", editable=True).text == "" and phone.frame().state_id == "markor.search"


def test_sort_by_date_orders_files(d):
    d.tap("More options", topmost=True)
    d.tap("Sort by", topmost=True)
    d.tap("Date modified (newest first)", topmost=True)
    assert d.check("sort_is", "date")
    s = d.state()
    top = sorted((f for f in s.files if f.folder == ""), key=lambda f: f.modified, reverse=True)
    shown = [t for t in d.texts("title") if t.endswith((".md", ".txt"))]
    assert shown == [f.name for f in top][: len(shown)]


def test_settings_switches_and_default_extension(phone, d):
    d.tap("More options", topmost=True)
    d.tap("Settings", topmost=True)
    before = d.state().line_numbers
    d.tap("Show line numbers", topmost=True)
    assert d.check("line_numbers_is", not before)
    d.tap("Auto-save", topmost=True)
    assert d.check("auto_save_is", False)
    d.tap("Default file extension", topmost=True)
    d.tap(".txt (Plain text)", topmost=True)
    assert d.check("default_ext_is", ".txt")
    phone.press_key("back")
    d.tap("Create new file", topmost=True)
    radios = {e.text: e.checked for e in d.elements() if e.checkable}
    assert radios == {"Markdown (.md)": False, "Plain text (.txt)": True}


def test_line_numbers_gutter_follows_setting(phone, d):
    d.state().line_numbers = True
    d.tap("todo.md", topmost=True)
    gutter = d.texts("line_numbers")
    lines = next(f for f in d.state().files if f.path == "todo.md").content.count("\n") + 1
    assert gutter == ["\n".join(str(i) for i in range(1, lines + 1))]
    assert phone.frame().state_id == "markor.editor#lines"
    phone.press_key("back")
    d.state().line_numbers = False
    d.tap("todo.md", topmost=True)
    assert not d.texts("line_numbers")
