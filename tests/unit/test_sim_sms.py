"""SMS Messenger on the simulated phone: seeded threads, reply, compose, context menu, delete, archive,
block, search, settings — all through taps, typing and keys, verified by the app's checkers."""

from __future__ import annotations

import random

import pytest

from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import START_TIME, Phone
from openmobile_core.sim.walk import random_walk
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy

PKG = "com.simplemobiletools.smsmessenger"


def _els(phone: Phone) -> list[UIElement]:
    return parse_hierarchy(phone.hierarchy())


def _find(phone: Phone, text: str | None = None, *, desc: str | None = None, rid: str | None = None):
    for e in _els(phone):
        if text is not None and e.text != text:
            continue
        if desc is not None and e.content_desc != desc:
            continue
        if rid is not None and e.resource_id != f"{PKG}:id/{rid}":
            continue
        return e
    return None


def _tap(phone: Phone, text: str | None = None, *, desc: str | None = None, rid: str | None = None) -> None:
    e = _find(phone, text, desc=desc, rid=rid)
    assert e is not None, f"no {text or desc or rid!r} on {phone.frame().state_id}"
    phone.tap(*e.bounds.center)


def _long(phone: Phone, text: str) -> None:
    e = _find(phone, text)
    assert e is not None, f"no {text!r} on {phone.frame().state_id}"
    phone.long_press(*e.bounds.center)


def _sid(phone: Phone) -> str:
    return phone.frame().state_id


def _ok(phone: Phone, name: str, *args) -> bool:
    return Check(PKG, name, args)(phone)


def _state(phone: Phone):
    return phone.app_state(PKG)


def _inbox_names(phone: Phone) -> list[str]:
    s = _state(phone)
    threads = sorted(
        (t for t in s.threads if not t.archived), key=lambda t: t.messages[-1].time, reverse=True
    )
    return [t.name for t in threads]


def _titles(phone: Phone) -> list[str]:
    return [e.text for e in _els(phone) if e.resource_id == f"{PKG}:id/title" and e.text != "Messages"]


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(PKG)
    return p


def test_seeded_threads_are_realistic_and_depend_on_the_seed():
    for seed in range(5):
        s = Phone(seed=seed).app_state(PKG)
        assert 12 <= len(s.threads) <= 30
        assert len({t.name for t in s.threads}) == len(s.threads)
        for t in s.threads:
            assert 2 <= len(t.messages) <= 15
            times = [m.time for m in t.messages]
            assert times == sorted(times) and times[-1] < START_TIME
            assert all(m.time.hour >= 7 for m in t.messages)
        assert any(m.outgoing for t in s.threads for m in t.messages)
        assert any(t.unread for t in s.threads) or seed  # unread threads are common, not guaranteed
    a, b = Phone(seed=1).app_state(PKG), Phone(seed=2).app_state(PKG)
    assert [t.name for t in a.threads] != [t.name for t in b.threads]


def test_conversation_list_newest_first_unread_bold_and_scrolls(phone):
    assert _sid(phone) == "sms.main"
    names = _inbox_names(phone)
    assert len(names) > 12
    shown = _titles(phone)
    assert shown == names[: len(shown)] and len(shown) < len(names)
    s = _state(phone)
    views = [v for layer in phone.frame().layers for v in layer.root.walk()]
    for t in s.threads:
        title = next((v for v in views if v.text == t.name and v.rid.endswith("/title")), None)
        if title is not None:
            assert bool(title.style.get("bold")) == t.unread, t.name
    phone.swipe(540, 1900, 540, 600)
    after = _titles(phone)
    assert set(after) - set(shown) and set(after) <= set(names)


def test_reply_with_enter_and_with_the_send_icon(phone):
    s = _state(phone)
    name = _inbox_names(phone)[0]
    thread = next(t for t in s.threads if t.name == name)
    thread.unread = True
    phone._dirty()
    _tap(phone, name)
    assert _sid(phone) == "sms.thread" and not thread.unread
    n = len(thread.messages)
    assert not _ok(phone, "message_sent", name, "see you at 8")
    _tap(phone, rid="thread_type_message")
    assert _sid(phone) == "sms.thread+kbd"
    phone.type_text("See you at 8")
    phone.press_key("enter")
    assert len(thread.messages) == n + 1 and thread.messages[-1].outgoing
    assert _ok(phone, "message_sent", name, "see you at 8")
    assert _ok(phone, "last_message_is", name, "See you at 8")
    assert phone.focused_text() == ""
    bodies = [e.text for e in _els(phone) if e.resource_id == f"{PKG}:id/thread_message_body"]
    assert bodies[-1].replace("\n", " ") == "See you at 8"  # the newest message is in view
    phone.type_text("Bringing dessert")
    _tap(phone, desc="Send")
    assert _ok(phone, "message_sent", name, "dessert") and len(thread.messages) == n + 2
    _tap(phone, desc="Send")  # nothing typed: nothing sent
    assert len(thread.messages) == n + 2


def test_bubbles_are_aligned_by_direction(phone):
    _tap(phone, _inbox_names(phone)[0])
    t = next(t for t in _state(phone).threads if t.name == _find(phone, rid="title").text)
    holders = [e for e in _els(phone) if e.resource_id == f"{PKG}:id/thread_message_holder"]
    assert holders and all(e.long_clickable for e in holders)
    visible = t.messages[-len(holders) :]
    for e, m in zip(holders, visible, strict=True):
        if m.outgoing:
            assert e.bounds.right == 1080 - 48 and e.bounds.left > 48
        else:
            assert e.bounds.left == 48 and e.bounds.right < 1080 - 48


def test_long_thread_opens_at_the_newest_message_and_scrolls_back(phone):
    s = _state(phone)
    t = max(s.threads, key=lambda t: (len(t.messages), -t.id))
    phone.push(PKG, "thread", tid=t.id)
    bodies = [e.text.replace("\n", " ") for e in _els(phone) if e.resource_id.endswith("thread_message_body")]
    assert bodies[-1] == t.messages[-1].text and t.messages[0].text not in bodies
    for _ in range(10):
        phone.swipe(540, 700, 540, 1800)
    bodies = [e.text.replace("\n", " ") for e in _els(phone) if e.resource_id.endswith("thread_message_body")]
    assert bodies[0] == t.messages[0].text


def test_new_conversation_suggestions_filter_as_you_type_and_send(phone):
    s = _state(phone)
    with_thread = {t.name for t in s.threads}
    contact = next(c for c in s.contacts if c.name not in with_thread and " " in c.name)
    _tap(phone, desc="Start conversation")
    assert _sid(phone) == "sms.new_conversation+kbd"
    all_rows = [e.text for e in _els(phone) if e.resource_id == f"{PKG}:id/title"]
    query = contact.name.split()[0][:3]
    phone.type_text(query)
    rows = [e.text for e in _els(phone) if e.resource_id == f"{PKG}:id/title"]
    assert contact.name in rows and len(rows) < len(all_rows)
    assert all(query.lower() in r.lower() for r in rows if r != "New conversation")
    _tap(phone, contact.name)
    assert _sid(phone) == "sms.new_conversation#to+kbd"
    assert _find(phone, rid="recipient") is not None
    phone.type_text("Hi! Long time no see")
    assert not _ok(phone, "thread_exists", contact.name)
    phone.press_key("enter")
    assert _sid(phone).startswith("sms.thread")
    assert _ok(phone, "thread_exists", contact.name)
    assert _ok(phone, "message_sent", contact.name, "long time no see")
    assert _ok(phone, "message_sent", contact.number, "long time")  # by number too
    phone.press_key("back")  # the thread replaced the compose screen: back goes to the list
    assert _sid(phone) == "sms.main" and _titles(phone)[0] == contact.name


def test_new_conversation_to_a_typed_number(phone):
    _tap(phone, desc="Start conversation")
    phone.type_text("(212) 555-0777")
    _tap(phone, "Send to (212) 555-0777")
    phone.type_text("Is this the bakery?")
    _tap(phone, desc="Send")
    assert _ok(phone, "thread_exists", "212-555-0777")
    assert _ok(phone, "message_sent", "(212) 555-0777", "bakery")


def test_long_press_menu_delete_needs_confirmation(phone):
    name = _inbox_names(phone)[2]
    _long(phone, name)
    assert _sid(phone) == "sms.thread_menu"
    _tap(phone, "Delete")
    assert _sid(phone) == "sms.delete_dialog"
    _tap(phone, "CANCEL")
    assert _sid(phone) == "sms.main" and _ok(phone, "thread_exists", name)
    _long(phone, name)
    _tap(phone, "Delete")
    _tap(phone, "DELETE")
    assert _sid(phone) == "sms.main"
    assert _ok(phone, "thread_absent", name) and not _ok(phone, "thread_exists", name)
    assert name not in _titles(phone)


def test_mark_read_unread_and_archive_from_the_context_menu(phone):
    name = _inbox_names(phone)[1]
    t = next(t for t in _state(phone).threads if t.name == name)
    was_unread = t.unread
    _long(phone, name)
    _tap(phone, "Mark as read" if was_unread else "Mark as unread")
    assert _ok(phone, "thread_unread" if not was_unread else "thread_read", name)
    _long(phone, name)
    _tap(phone, "Archive")
    assert _ok(phone, "thread_archived", name) and not _ok(phone, "thread_in_inbox", name)
    assert name not in _titles(phone)
    _tap(phone, desc="More options")
    assert _sid(phone) == "sms.main_more"
    _tap(phone, "Archived conversations")
    assert _sid(phone) == "sms.archived"
    assert name in _titles(phone)
    _long(phone, name)
    _tap(phone, "Unarchive")
    assert _ok(phone, "thread_in_inbox", name)
    phone.press_key("back")
    assert name in _titles(phone)


def test_mark_all_as_read(phone):
    s = _state(phone)
    s.threads[0].unread = True
    phone._dirty()
    _tap(phone, desc="More options")
    _tap(phone, "Mark all as read")
    assert not any(t.unread for t in s.threads)
    assert _ok(phone, "thread_read", s.threads[0].name)


def test_block_from_the_thread_menu_replaces_the_compose_bar(phone):
    name = _inbox_names(phone)[0]
    _tap(phone, name)
    _tap(phone, desc="More options")
    assert _sid(phone) == "sms.thread_more"
    _tap(phone, "Block number")
    assert _ok(phone, "number_blocked", name)
    assert _sid(phone) == "sms.thread#blocked"
    assert _find(phone, rid="thread_type_message") is None
    _tap(phone, "Unblock")
    assert _ok(phone, "number_unblocked", name) and _sid(phone) == "sms.thread"
    assert _find(phone, rid="thread_type_message") is not None


def test_delete_one_message_with_long_press(phone):
    name = _inbox_names(phone)[0]
    _tap(phone, name)
    _tap(phone, rid="thread_type_message")
    phone.type_text("Unique note 4711")
    phone.press_key("enter")
    phone.press_key("back")  # keyboard
    assert _ok(phone, "message_exists", "unique note 4711")
    holders = [e for e in _els(phone) if e.resource_id == f"{PKG}:id/thread_message_holder"]
    phone.long_press(*holders[-1].bounds.center)
    assert _sid(phone) == "sms.message_menu"
    _tap(phone, "Delete")
    assert _sid(phone) == "sms.delete_dialog"
    _tap(phone, "DELETE")
    assert _sid(phone) == "sms.thread"
    assert _ok(phone, "message_absent", "Unique note 4711") and _ok(phone, "thread_exists", name)


def test_thread_overflow_details_and_delete_conversation(phone):
    name = _inbox_names(phone)[0]
    t = next(t for t in _state(phone).threads if t.name == name)
    _tap(phone, name)
    _tap(phone, desc="More options")
    _tap(phone, "Details")
    assert _sid(phone) == "sms.details"
    assert _find(phone, t.number) is not None
    assert _find(phone, f"{sum(not m.outgoing for m in t.messages)} received, "
                 f"{sum(m.outgoing for m in t.messages)} sent") is not None  # fmt: skip
    phone.press_key("back")
    assert _sid(phone) == "sms.thread"
    _tap(phone, desc="More options")
    _tap(phone, "Delete conversation")
    _tap(phone, "DELETE")
    assert _sid(phone) == "sms.main" and _ok(phone, "thread_absent", name)


def test_search_filters_messages_and_opens_the_thread(phone):
    s = _state(phone)
    t = next(t for t in s.threads if not t.archived)
    word = max(t.messages[-1].text.split(), key=len).strip(".,!?")
    _tap(phone, desc="Search")
    assert _sid(phone) == "sms.search+kbd"
    phone.type_text(word)
    assert _sid(phone) == "sms.search#results+kbd"
    results = [e for e in _els(phone) if e.resource_id == f"{PKG}:id/summary"]
    assert results and all(word.lower() in e.text.lower() or e.text.startswith("(") for e in results)
    phone.clear_text()
    phone.type_text("zzqx nothing")
    assert _sid(phone) == "sms.search#none+kbd"
    assert _find(phone, 'No results for "zzqx nothing"') is not None
    phone.clear_text()
    phone.type_text(word)
    phone.press_key("back")
    _tap(phone, rid="search_result")
    assert _sid(phone).startswith("sms.thread")


def test_settings_font_size_delivery_reports_and_send_on_enter(phone):
    _tap(phone, desc="More options")
    _tap(phone, "Settings")
    assert _sid(phone) == "sms.settings"
    _tap(phone, "Font size")
    assert _sid(phone) == "sms.font_size"
    _tap(phone, "Extra large")
    assert _ok(phone, "font_size_is", "Extra large") and _find(phone, "Extra large") is not None
    _tap(phone, "Theme")
    _tap(phone, "Dark")
    assert _ok(phone, "theme_is", "Dark")
    assert not _ok(phone, "delivery_reports_is", True)
    _tap(phone, "Delivery reports")
    assert _ok(phone, "delivery_reports_is", True)
    _tap(phone, "Send message on Enter")
    assert _ok(phone, "send_on_enter_is", False)
    phone.press_key("back")
    name = _inbox_names(phone)[0]
    _tap(phone, name)
    t = next(t for t in _state(phone).threads if t.name == name)
    n = len(t.messages)
    _tap(phone, rid="thread_type_message")
    phone.type_text("line one")
    phone.press_key("enter")  # a newline now, not a send
    assert len(t.messages) == n and phone.focused_text() == "line one\n"
    phone.type_text("line two")
    _tap(phone, desc="Send")
    assert t.messages[-1].text == "line one\nline two"
    stamps = [e.text for e in _els(phone) if e.text.endswith("Delivered")]
    assert len(stamps) == 1


def test_blocked_numbers_screen_adds_and_unblocks(phone):
    s = _state(phone)
    before = list(s.blocked)
    phone.push(PKG, "settings")
    _tap(phone, "Manage blocked numbers")
    assert _sid(phone) == "sms.blocked"
    _tap(phone, rid="number")
    phone.type_text("(408) 555-0100")
    phone.press_key("enter")
    assert _ok(phone, "number_blocked", "4085550100")
    assert _find(phone, "(408) 555-0100") is not None
    _tap(phone, "(408) 555-0100")
    assert _ok(phone, "number_unblocked", "(408) 555-0100") and s.blocked == before


def test_screens_render_and_state_ids_are_stable(phone):
    first = (_sid(phone), phone.screenshot(), phone.hierarchy())
    name = _inbox_names(phone)[0]
    _tap(phone, name)
    thread_id = _sid(phone)
    phone.press_key("back")
    assert _sid(phone) == first[0]
    _tap(phone, name)
    assert _sid(phone) == thread_id
    again = Phone(seed=0)
    again.launch(PKG)
    assert (again.frame().state_id, again.screenshot(), again.hierarchy()) == first


def test_checkers_are_json_round_trippable_and_many():
    from openmobile_core.sim.apps.sms import SmsApp

    names = sorted(SmsApp().checkers())
    assert len(names) >= 6
    for n in ("message_sent", "thread_exists", "thread_absent", "message_absent"):
        assert n in names
    check = Check.from_dict({"app": PKG, "name": "thread_absent", "args": ["Nobody Here"]})
    assert check(Phone(seed=0))


def test_catalog_entry_has_enough_templates_kinds_and_funcs():
    from openmobile_core.sim.apps.sms import SmsApp

    app = SmsApp()
    assert 8 <= len(app.screens) <= 16
    assert len({s.kind for s in app.screens.values()}) >= 6
    assert all(len(s.functionalities) >= 2 for s in app.screens.values())
    assert sum(len(s.functionalities) for s in app.screens.values()) >= 45


def test_short_random_walk_is_deterministic():
    def run() -> tuple[str, bytes]:
        p = Phone(seed=7)
        random_walk(p, PKG, 150, random.Random("sms-walk"))
        return p.hierarchy(), p.screenshot()

    assert run() == run()
