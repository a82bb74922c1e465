"""SMS Messenger on the simulated phone: seeded threads, reply, compose, context menu, delete, archive,
block, search, settings — all through taps, typing and keys, verified by the app's checkers."""

from __future__ import annotations

import random

from openmobile_core.sim.apps.sms.state import SmsContact, SmsMessage
from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import START_TIME, Phone
from openmobile_core.sim.walk import random_walk
from tests.sim_driver import SimDriver, app_fixtures

PKG = "com.simplemobiletools.smsmessenger"


def _inbox_names(d: SimDriver) -> list[str]:
    s = d.state()
    threads = sorted(
        (t for t in s.threads if not t.archived), key=lambda t: t.messages[-1].time, reverse=True
    )
    return [t.name for t in threads]


def _titles(d: SimDriver) -> list[str]:
    return [t for t in d.texts("title") if t != "Messages"]


phone, d = app_fixtures(PKG)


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


def test_state_records_carry_the_sms_names():
    s = Phone(seed=0).app_state(PKG)
    assert all(isinstance(m, SmsMessage) for t in s.threads for m in t.messages)
    assert s.contacts and all(isinstance(c, SmsContact) for c in s.contacts)


def test_conversation_list_newest_first_unread_bold_and_scrolls(phone, d):
    assert d.state_id() == "sms.main"
    names = _inbox_names(d)
    assert len(names) > 12
    shown = _titles(d)
    assert shown == names[: len(shown)] and len(shown) < len(names)
    s = d.state()
    views = [v for layer in phone.frame().layers for v in layer.root.walk()]
    for t in s.threads:
        title = next((v for v in views if v.text == t.name and v.rid.endswith("/title")), None)
        if title is not None:
            assert bool(title.style.get("bold")) == t.unread, t.name
    phone.swipe(540, 1900, 540, 600)
    after = _titles(d)
    assert set(after) - set(shown) and set(after) <= set(names)


def test_reply_with_enter_and_with_the_send_icon(phone, d):
    s = d.state()
    name = _inbox_names(d)[0]
    thread = next(t for t in s.threads if t.name == name)
    thread.unread = True
    phone._dirty()
    d.tap(text=name)
    assert d.state_id() == "sms.thread" and not thread.unread
    n = len(thread.messages)
    assert not d.check("message_sent", name, "see you at 8")
    d.tap(rid="thread_type_message")
    assert d.state_id() == "sms.thread+kbd"
    phone.type_text("See you at 8")
    phone.press_key("enter")
    assert len(thread.messages) == n + 1 and thread.messages[-1].outgoing
    assert d.check("message_sent", name, "see you at 8")
    assert d.check("last_message_is", name, "See you at 8")
    assert phone.focused_text() == ""
    bodies = d.texts("thread_message_body")
    assert bodies[-1].replace("\n", " ") == "See you at 8"  # the newest message is in view
    phone.type_text("Bringing dessert")
    d.tap(desc="Send")
    assert d.check("message_sent", name, "dessert") and len(thread.messages) == n + 2
    d.tap(desc="Send")  # nothing typed: nothing sent
    assert len(thread.messages) == n + 2


def test_bubbles_are_aligned_by_direction(d):
    d.tap(text=_inbox_names(d)[0])
    t = next(t for t in d.state().threads if t.name == d.find(rid="title").text)
    holders = d.find_all(rid="thread_message_holder")
    assert holders and all(e.long_clickable for e in holders)
    visible = t.messages[-len(holders) :]
    for e, m in zip(holders, visible, strict=True):
        if m.outgoing:
            assert e.bounds.right == 1080 - 48 and e.bounds.left > 48
        else:
            assert e.bounds.left == 48 and e.bounds.right < 1080 - 48


def test_long_thread_opens_at_the_newest_message_and_scrolls_back(phone, d):
    s = d.state()
    t = max(s.threads, key=lambda t: (len(t.messages), -t.id))
    phone.push(PKG, "thread", tid=t.id)
    bodies = [
        e.text.replace("\n", " ") for e in d.elements() if e.resource_id.endswith("thread_message_body")
    ]
    assert bodies[-1] == t.messages[-1].text and t.messages[0].text not in bodies
    for _ in range(10):
        phone.swipe(540, 700, 540, 1800)
    bodies = [
        e.text.replace("\n", " ") for e in d.elements() if e.resource_id.endswith("thread_message_body")
    ]
    assert bodies[0] == t.messages[0].text


def test_new_conversation_suggestions_filter_as_you_type_and_send(phone, d):
    s = d.state()
    with_thread = {t.name for t in s.threads}
    contact = next(c for c in s.contacts if c.name not in with_thread and " " in c.name)
    d.tap(desc="Start conversation")
    assert d.state_id() == "sms.new_conversation+kbd"
    all_rows = d.texts("title")
    query = contact.name.split()[0][:3]
    phone.type_text(query)
    rows = d.texts("title")
    assert contact.name in rows and len(rows) < len(all_rows)
    assert all(query.lower() in r.lower() for r in rows if r != "New conversation")
    d.tap(text=contact.name)
    assert d.state_id() == "sms.new_conversation#to+kbd"
    assert d.find(rid="recipient") is not None
    phone.type_text("Hi! Long time no see")
    assert not d.check("thread_exists", contact.name)
    phone.press_key("enter")
    assert d.state_id().startswith("sms.thread")
    assert d.check("thread_exists", contact.name)
    assert d.check("message_sent", contact.name, "long time no see")
    assert d.check("message_sent", contact.number, "long time")  # by number too
    phone.press_key("back")  # the thread replaced the compose screen: back goes to the list
    assert d.state_id() == "sms.main" and _titles(d)[0] == contact.name


def test_new_conversation_to_a_typed_number(phone, d):
    d.tap(desc="Start conversation")
    phone.type_text("(212) 555-0777")
    d.tap(text="Send to (212) 555-0777")
    phone.type_text("Is this the bakery?")
    d.tap(desc="Send")
    assert d.check("thread_exists", "212-555-0777")
    assert d.check("message_sent", "(212) 555-0777", "bakery")


def test_long_press_menu_delete_needs_confirmation(d):
    name = _inbox_names(d)[2]
    d.long_press(text=name)
    assert d.state_id() == "sms.thread_menu"
    d.tap(text="Delete")
    assert d.state_id() == "sms.delete_dialog"
    d.tap(text="CANCEL")
    assert d.state_id() == "sms.main" and d.check("thread_exists", name)
    d.long_press(text=name)
    d.tap(text="Delete")
    d.tap(text="DELETE")
    assert d.state_id() == "sms.main"
    assert d.check("thread_absent", name) and not d.check("thread_exists", name)
    assert name not in _titles(d)


def test_mark_read_unread_and_archive_from_the_context_menu(phone, d):
    name = _inbox_names(d)[1]
    t = next(t for t in d.state().threads if t.name == name)
    was_unread = t.unread
    d.long_press(text=name)
    d.tap(text="Mark as read" if was_unread else "Mark as unread")
    assert d.check("thread_unread" if not was_unread else "thread_read", name)
    d.long_press(text=name)
    d.tap(text="Archive")
    assert d.check("thread_archived", name) and not d.check("thread_in_inbox", name)
    assert name not in _titles(d)
    d.tap(desc="More options")
    assert d.state_id() == "sms.main_more"
    d.tap(text="Archived conversations")
    assert d.state_id() == "sms.archived"
    assert name in _titles(d)
    d.long_press(text=name)
    d.tap(text="Unarchive")
    assert d.check("thread_in_inbox", name)
    phone.press_key("back")
    assert name in _titles(d)


def test_mark_all_as_read(phone, d):
    s = d.state()
    s.threads[0].unread = True
    phone._dirty()
    d.tap(desc="More options")
    d.tap(text="Mark all as read")
    assert not any(t.unread for t in s.threads)
    assert d.check("thread_read", s.threads[0].name)


def test_block_from_the_thread_menu_replaces_the_compose_bar(d):
    name = _inbox_names(d)[0]
    d.tap(text=name)
    d.tap(desc="More options")
    assert d.state_id() == "sms.thread_more"
    d.tap(text="Block number")
    assert d.check("number_blocked", name)
    assert d.state_id() == "sms.thread#blocked"
    assert d.find(rid="thread_type_message") is None
    d.tap(text="Unblock")
    assert d.check("number_unblocked", name) and d.state_id() == "sms.thread"
    assert d.find(rid="thread_type_message") is not None


def test_delete_one_message_with_long_press(phone, d):
    name = _inbox_names(d)[0]
    d.tap(text=name)
    d.tap(rid="thread_type_message")
    phone.type_text("Unique note 4711")
    phone.press_key("enter")
    phone.press_key("back")  # keyboard
    assert d.check("message_exists", "unique note 4711")
    holders = d.find_all(rid="thread_message_holder")
    phone.long_press(*holders[-1].bounds.center)
    assert d.state_id() == "sms.message_menu"
    d.tap(text="Delete")
    assert d.state_id() == "sms.delete_dialog"
    d.tap(text="DELETE")
    assert d.state_id() == "sms.thread"
    assert d.check("message_absent", "Unique note 4711") and d.check("thread_exists", name)


def test_thread_overflow_details_and_delete_conversation(phone, d):
    name = _inbox_names(d)[0]
    t = next(t for t in d.state().threads if t.name == name)
    d.tap(text=name)
    d.tap(desc="More options")
    d.tap(text="Details")
    assert d.state_id() == "sms.details"
    assert d.find(text=t.number) is not None
    assert d.find(text=f"{sum(not m.outgoing for m in t.messages)} received, "
                 f"{sum(m.outgoing for m in t.messages)} sent") is not None  # fmt: skip
    phone.press_key("back")
    assert d.state_id() == "sms.thread"
    d.tap(desc="More options")
    d.tap(text="Delete conversation")
    d.tap(text="DELETE")
    assert d.state_id() == "sms.main" and d.check("thread_absent", name)


def test_search_filters_messages_and_opens_the_thread(phone, d):
    s = d.state()
    t = next(t for t in s.threads if not t.archived)
    word = max(t.messages[-1].text.split(), key=len).strip(".,!?")
    d.tap(desc="Search")
    assert d.state_id() == "sms.search+kbd"
    phone.type_text(word)
    assert d.state_id() == "sms.search#results+kbd"
    results = d.find_all(rid="summary")
    assert results and all(word.lower() in e.text.lower() or e.text.startswith("(") for e in results)
    phone.clear_text()
    phone.type_text("zzqx nothing")
    assert d.state_id() == "sms.search#none+kbd"
    assert d.find(text='No results for "zzqx nothing"') is not None
    phone.clear_text()
    phone.type_text(word)
    phone.press_key("back")
    d.tap(rid="search_result")
    assert d.state_id().startswith("sms.thread")


def test_settings_font_size_delivery_reports_and_send_on_enter(phone, d):
    d.tap(desc="More options")
    d.tap(text="Settings")
    assert d.state_id() == "sms.settings"
    d.tap(text="Font size")
    assert d.state_id() == "sms.font_size"
    d.tap(text="Extra large")
    assert d.check("font_size_is", "Extra large") and d.find(text="Extra large") is not None
    d.tap(text="Theme")
    d.tap(text="Dark")
    assert d.check("theme_is", "Dark")
    assert not d.check("delivery_reports_is", True)
    d.tap(text="Delivery reports")
    assert d.check("delivery_reports_is", True)
    d.tap(text="Send message on Enter")
    assert d.check("send_on_enter_is", False)
    phone.press_key("back")
    name = _inbox_names(d)[0]
    d.tap(text=name)
    t = next(t for t in d.state().threads if t.name == name)
    n = len(t.messages)
    d.tap(rid="thread_type_message")
    phone.type_text("line one")
    phone.press_key("enter")  # a newline now, not a send
    assert len(t.messages) == n and phone.focused_text() == "line one\n"
    phone.type_text("line two")
    d.tap(desc="Send")
    assert t.messages[-1].text == "line one\nline two"
    stamps = [e.text for e in d.elements() if e.text.endswith("Delivered")]
    assert len(stamps) == 1


def test_blocked_numbers_screen_adds_and_unblocks(phone, d):
    s = d.state()
    before = list(s.blocked)
    phone.push(PKG, "settings")
    d.tap(text="Manage blocked numbers")
    assert d.state_id() == "sms.blocked"
    d.tap(rid="number")
    phone.type_text("(408) 555-0100")
    phone.press_key("enter")
    assert d.check("number_blocked", "4085550100")
    assert d.find(text="(408) 555-0100") is not None
    d.tap(text="(408) 555-0100")
    assert d.check("number_unblocked", "(408) 555-0100") and s.blocked == before


def test_screens_render_and_state_ids_are_stable(phone, d):
    first = (d.state_id(), phone.screenshot(), phone.hierarchy())
    name = _inbox_names(d)[0]
    d.tap(text=name)
    thread_id = d.state_id()
    phone.press_key("back")
    assert d.state_id() == first[0]
    d.tap(text=name)
    assert d.state_id() == thread_id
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
