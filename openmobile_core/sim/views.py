"""The view tree a screen builds: one node list feeds the renderer, the XML dump and input dispatch.

Over 400 lines on purpose: ``UI`` is the one layout vocabulary of every screen, sharing one y cursor.

Screens never draw or serialise themselves; they call the ``UI`` layout helpers, which place
``View`` nodes at absolute pixel positions. Because pixels, XML bounds and tap hit-testing all come
from the same nodes, they cannot disagree.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

from openmobile_core.sim import theme as T

# How a node is drawn (``sim.render``) and whether it is a window of its own (``sim.xmldump``).
ViewKind = Literal[
    "root",
    "content",
    "group",
    "appbar",
    "text",
    "icon",
    "row",
    "divider",
    "switch",
    "checkbox",
    "field",
    "button",
    "tab",
    "chip",
    "picker",
    "picker_item",
    "scroll",
    "fab",
    "card",
    "cell",
    "appicon",
    "dialog",
    "menu",
    "menuitem",
    "radio",
    "scrim",
    "popup_layer",
    "keyboard",
]
VIEW_KINDS: frozenset[str] = frozenset(get_args(ViewKind))

Handler = Callable[[], None]
ScrollHandler = Callable[[int], None]


@dataclass
class View:
    """One on-screen node. ``kind`` picks how it is drawn; ``cls`` is its Android class."""

    kind: ViewKind
    cls: str
    rect: tuple[int, int, int, int]
    text: str = ""
    desc: str = ""
    rid: str = ""
    hint: str = ""
    clickable: bool = False
    long_clickable: bool = False
    checkable: bool = False
    checked: bool = False
    focusable: bool = False
    focused: bool = False
    scrollable: bool = False
    selected: bool = False
    enabled: bool = True
    password: bool = False
    on_click: Handler | None = None
    on_long_click: Handler | None = None
    on_scroll: ScrollHandler | None = None
    func: str | None = None  # ground-truth functionality id (side channel only)
    full: tuple[int, int, int, int] | None = None  # drawn rect before clipping (set by the phone)
    style: dict[str, Any] = field(default_factory=dict)
    children: list[View] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.kind not in VIEW_KINDS:
            raise ValueError(f"unknown view kind {self.kind!r}; the kinds are {sorted(VIEW_KINDS)}")

    def walk(self) -> Iterator[View]:
        yield self
        for child in self.children:
            yield from child.walk()


@dataclass
class Entry:
    """One screen on an app's back stack: which template, its arguments, and its live UI state."""

    screen: str
    args: dict[str, Any] = field(default_factory=dict)
    scroll: dict[str, int] = field(default_factory=dict)
    form: dict[str, str] = field(default_factory=dict)
    focus: str | None = None


class UI:
    """Layout helpers that append views top to bottom inside the content area."""

    def __init__(
        self, package: str, entry: Entry, *, top: int = T.CONTENT_TOP, bottom: int = T.CONTENT_BOTTOM
    ) -> None:
        self.package = package
        self.entry = entry
        self.root = View("root", "android.widget.FrameLayout", (0, 0, T.WIDTH, T.HEIGHT))
        self.content = View("content", "android.widget.LinearLayout", (0, top, T.WIDTH, bottom))
        self.root.children.append(self.content)
        self.y = top
        self.bottom = bottom
        self._parents: list[View] = [self.content]
        self._scroll = entry.scroll
        self.focus = entry.focus
        self.form = entry.form
        self.overlays: list[View] = []
        self.fields: dict[str, dict[str, Any]] = {}
        self.title = ""

    # plumbing ----------------------------------------------------------------------------------
    def add(self, view: View) -> View:
        self._parents[-1].children.append(view)
        return view

    def rid(self, name: str) -> str:
        return f"{self.package}:id/{name}" if name else ""

    def _advance(self, h: int) -> tuple[int, int]:
        top = self.y
        self.y += h
        return top, self.y

    # chrome ------------------------------------------------------------------------------------
    def app_bar(
        self,
        title: str,
        *,
        back: Handler | None = None,
        actions: tuple = (),
        color: tuple[int, int, int] = T.BG,
    ) -> None:
        """Title bar above the content; ``actions`` are (icon, desc, handler, func) tuples."""
        self.title = title
        bar = View(
            "appbar",
            "android.view.ViewGroup",
            (0, T.STATUS_H, T.WIDTH, T.CONTENT_TOP),
            rid=self.rid("toolbar"),
            style={"bg": color},
        )
        x = T.MARGIN
        if back is not None:
            bar.children.append(
                View(
                    "icon",
                    "android.widget.ImageButton",
                    (12, T.STATUS_H + 24, 132, T.STATUS_H + 144),
                    desc="Navigate up",
                    clickable=True,
                    focusable=True,
                    on_click=back,
                    style={"icon": "back"},
                )
            )
            x = 156
        bar.children.append(
            View(
                "text",
                "android.widget.TextView",
                (x, T.STATUS_H, 760, T.CONTENT_TOP),
                text=title,
                rid=self.rid("title"),
                style={"size": T.TITLE, "bold": True},
            )
        )
        right = T.WIDTH - 12
        for icon, desc, handler, func in reversed(actions):
            bar.children.append(
                View(
                    "icon",
                    "android.widget.ImageButton",
                    (right - 120, T.STATUS_H + 24, right, T.STATUS_H + 144),
                    desc=desc,
                    clickable=True,
                    focusable=True,
                    on_click=handler,
                    func=func,
                    style={"icon": icon},
                )
            )
            right -= 120
        self.root.children.insert(0, bar)

    # content -----------------------------------------------------------------------------------
    def text(
        self,
        text: str,
        *,
        size: int = T.BODY,
        color: tuple[int, int, int] = T.TEXT,
        rid: str = "",
        bold: bool = False,
        h: int | None = None,
        align: str = "left",
        on_click: Handler | None = None,
        func: str | None = None,
    ) -> View:
        height = h or int(size * 1.9)
        top, bottom = self._advance(height)
        return self.add(
            View(
                "text",
                "android.widget.TextView",
                (T.MARGIN, top, T.WIDTH - T.MARGIN, bottom),
                text=text,
                rid=self.rid(rid),
                clickable=on_click is not None,
                on_click=on_click,
                func=func,
                style={"size": size, "color": color, "bold": bold, "align": align},
            )
        )

    def header(self, text: str) -> View:
        return self.text(text, size=T.SMALL, color=T.PRIMARY, bold=True, h=110, rid="header")

    def spacer(self, h: int = 24) -> None:
        self._advance(h)

    def divider(self) -> None:
        top, _ = self._advance(2)
        self.add(View("divider", "android.view.View", (T.MARGIN, top, T.WIDTH - T.MARGIN, top + 2)))

    def row(
        self,
        title: str,
        subtitle: str = "",
        *,
        on_click: Handler | None = None,
        on_long_click: Handler | None = None,
        rid: str = "row",
        func: str | None = None,
        trailing: str | None = None,
        checked: bool = False,
        on_toggle: Handler | None = None,
        trailing_func: str | None = None,
        icon: str | None = None,
        desc: str = "",
        selected: bool = False,
        meta: str = "",
    ) -> View:
        """A list row (title, optional subtitle/meta) with an optional switch or checkbox at the end."""
        h = T.ROW_H if subtitle else T.ROW1_H
        top, bottom = self._advance(h)
        row = View(
            "row",
            "android.widget.LinearLayout",
            (0, top, T.WIDTH, bottom),
            rid=self.rid(rid),
            clickable=on_click is not None,
            long_clickable=on_long_click is not None,
            focusable=on_click is not None,
            on_click=on_click,
            on_long_click=on_long_click,
            func=func,
            desc=desc,
            selected=selected,
            style={"divider": True},
        )
        left = T.MARGIN
        if icon:
            row.children.append(
                View(
                    "icon",
                    "android.widget.ImageView",
                    (T.MARGIN, top + (h - 96) // 2, T.MARGIN + 96, top + (h + 96) // 2),
                    style={"icon": icon},
                )
            )
            left = T.MARGIN + 132
        right = T.WIDTH - T.MARGIN - (170 if trailing else 0)
        if meta:
            meta_w = T.text_width(meta, T.SMALL) + 16
            row.children.append(
                View(
                    "text",
                    "android.widget.TextView",
                    (right - meta_w, top, right, bottom),
                    text=meta,
                    rid=self.rid("meta"),
                    style={"size": T.SMALL, "color": T.TEXT2, "align": "right"},
                )
            )
            right -= meta_w + 16
        if subtitle:
            row.children.append(
                View(
                    "text",
                    "android.widget.TextView",
                    (left, top + 20, right, top + 96),
                    text=title,
                    rid=self.rid("title"),
                    style={"size": T.BODY},
                )
            )
            row.children.append(
                View(
                    "text",
                    "android.widget.TextView",
                    (left, top + 92, right, bottom - 12),
                    text=subtitle,
                    rid=self.rid("summary"),
                    style={"size": T.SMALL, "color": T.TEXT2},
                )
            )
        else:
            row.children.append(
                View(
                    "text",
                    "android.widget.TextView",
                    (left, top, right, bottom),
                    text=title,
                    rid=self.rid("title"),
                    style={"size": T.BODY},
                )
            )
        if trailing in ("switch", "checkbox"):
            cls = "android.widget.Switch" if trailing == "switch" else "android.widget.CheckBox"
            w = 150 if trailing == "switch" else 110
            x2 = T.WIDTH - T.MARGIN
            row.children.append(
                View(
                    trailing,
                    cls,
                    (x2 - w, top + (h - 90) // 2, x2, top + (h + 90) // 2),
                    rid=self.rid(trailing),
                    desc=title,
                    checkable=True,
                    checked=checked,
                    clickable=on_toggle is not None,
                    focusable=True,
                    on_click=on_toggle,
                    func=trailing_func or func,
                )
            )
        return self.add(row)

    def toggle_row(
        self,
        trailing: Literal["switch", "checkbox"],
        title: str,
        checked: bool,
        on_toggle: Handler,
        *,
        subtitle: str = "",
        func: str | None = None,
        rid: str | None = None,
        on_click: Handler | None = None,
        on_long_click: Handler | None = None,
    ) -> View:
        """A row ending in a switch or checkbox (``rid`` by default ``switch_row``/``checkbox_row``);
        tapping the row toggles it unless ``on_click`` is given."""
        return self.row(
            title,
            subtitle,
            on_click=on_click or on_toggle,
            on_long_click=on_long_click,
            rid=rid or f"{trailing}_row",
            func=func,
            trailing=trailing,
            checked=checked,
            on_toggle=on_toggle,
        )

    switch_row = functools.partialmethod(toggle_row, "switch")
    checkbox_row = functools.partialmethod(toggle_row, "checkbox")

    def field(
        self,
        key: str,
        label: str,
        *,
        value: str | None = None,
        hint: str = "",
        multiline: bool = False,
        password: bool = False,
        func: str | None = None,
        on_submit: Handler | None = None,
        rid: str | None = None,
        lines: int = 1,
    ) -> View:
        """An outlined text field; its text lives in the screen entry's form under ``key``."""
        text = self.form.get(key, value or "")
        self.form.setdefault(key, text)
        h = 190 + (lines - 1) * 60
        top, bottom = self._advance(h)
        focused = self.focus == key

        entry = self.entry

        def focus() -> None:
            entry.focus = key

        view = View(
            "field",
            "android.widget.EditText",
            (T.MARGIN, top + 40, T.WIDTH - T.MARGIN, bottom - 10),
            text=text,
            hint=hint or label,
            rid=self.rid(rid or key),
            clickable=True,
            focusable=True,
            focused=focused,
            long_clickable=True,
            password=password,
            on_click=focus,
            func=func,
            style={"label": label, "multiline": multiline},
        )
        self.fields[key] = {"multiline": multiline, "on_submit": on_submit, "view": view}
        return self.add(view)

    def button(
        self,
        text: str,
        on_click: Handler,
        *,
        func: str | None = None,
        style: str = "filled",
        rid: str = "button",
        enabled: bool = True,
    ) -> View:
        top, bottom = self._advance(150)
        return self.add(
            View(
                "button",
                "android.widget.Button",
                (T.MARGIN, top + 20, T.WIDTH - T.MARGIN, bottom - 10),
                text=text,
                rid=self.rid(rid),
                clickable=enabled,
                focusable=True,
                enabled=enabled,
                on_click=on_click,
                func=func,
                style={"variant": style},
            )
        )

    def buttons(self, items: list[tuple[str, Handler, str | None]], *, rid: str = "button") -> None:
        """Side-by-side buttons: (text, handler, func)."""
        top, bottom = self._advance(150)
        n = max(1, len(items))
        w = (T.WIDTH - 2 * T.MARGIN - (n - 1) * 24) // n
        for i, (text, handler, func) in enumerate(items):
            x = T.MARGIN + i * (w + 24)
            self.add(
                View(
                    "button",
                    "android.widget.Button",
                    (x, top + 20, x + w, bottom - 10),
                    text=text,
                    rid=self.rid(rid),
                    clickable=True,
                    focusable=True,
                    on_click=handler,
                    func=func,
                    style={"variant": "outlined" if i else "filled"},
                )
            )

    def tabs(
        self,
        labels: list[str],
        selected: int,
        on_select: Callable[[int], Handler],
        *,
        func: str | None = None,
    ) -> None:
        top, bottom = self._advance(132)
        w = T.WIDTH // max(1, len(labels))
        for i, label in enumerate(labels):
            self.add(
                View(
                    "tab",
                    "android.widget.TextView",
                    (i * w, top, (i + 1) * w, bottom),
                    text=label,
                    rid=self.rid("tab"),
                    clickable=True,
                    focusable=True,
                    selected=i == selected,
                    on_click=on_select(i),
                    func=func,
                )
            )

    def chips(
        self,
        labels: list[str],
        selected: int | None,
        on_select: Callable[[int], Handler],
        *,
        func: str | None = None,
    ) -> None:
        top, bottom = self._advance(130)
        x = T.MARGIN
        for i, label in enumerate(labels):
            w = T.text_width(label, T.SMALL) + 72
            if x + w > T.WIDTH - T.MARGIN:
                break
            self.add(
                View(
                    "chip",
                    "android.widget.CompoundButton",
                    (x, top + 20, x + w, bottom - 20),
                    text=label,
                    rid=self.rid("chip"),
                    clickable=True,
                    focusable=True,
                    checkable=True,
                    checked=i == selected,
                    on_click=on_select(i),
                    func=func,
                )
            )
            x += w + 20

    def picker(
        self,
        key: str,
        values: list[str],
        index: int,
        on_change: Callable[[int], None],
        *,
        label: str = "",
        x: tuple[int, int] | None = None,
        func: str | None = None,
        advance: bool = True,
    ) -> View:
        """A number wheel: swipe up/down or tap the neighbours to move; the middle value is chosen."""
        left, right = x or (T.MARGIN, T.WIDTH - T.MARGIN)
        top = self.y
        if advance:
            self._advance(420)
        index = max(0, min(index, len(values) - 1))

        def step(delta: int) -> Handler:
            return lambda: on_change(max(0, min(len(values) - 1, index + delta)))

        wheel = View(
            "picker",
            "android.widget.NumberPicker",
            (left, top, right, top + 420),
            rid=self.rid(key),
            scrollable=True,
            desc=label,
            func=func,
            on_scroll=lambda dy: on_change(max(0, min(len(values) - 1, index + (1 if dy > 0 else -1)))),
        )
        for offset, (y0, y1) in zip(
            (-1, 0, 1), ((top, top + 140), (top + 140, top + 280), (top + 280, top + 420)), strict=True
        ):
            i = index + offset
            if 0 <= i < len(values):
                wheel.children.append(
                    View(
                        "picker_item",
                        "android.widget.Button" if offset else "android.widget.EditText",
                        (left, y0, right, y1),
                        text=values[i],
                        rid=self.rid("numberpicker_input") if not offset else "",
                        clickable=offset != 0,
                        focusable=True,
                        selected=offset == 0,
                        on_click=step(offset) if offset else None,
                        func=func,
                    )
                )
        return self.add(wheel)

    def empty(self, text: str) -> View:
        return self.text(text, size=T.BODY, color=T.TEXT2, h=300, align="center", rid="empty")

    @contextlib.contextmanager
    def scroll(self, rid: str = "list", bottom: int | None = None) -> Iterator[View]:
        """Everything added inside scrolls as one list; the offset lives in the screen entry."""
        top = self.y
        bottom = bottom or self.bottom
        offset = self._scroll.get(rid, 0)
        container = View(
            "scroll",
            "androidx.recyclerview.widget.RecyclerView",
            (0, top, T.WIDTH, bottom),
            rid=self.rid(rid),
            scrollable=True,
        )
        self.add(container)
        self._parents.append(container)
        self.y = top - offset
        try:
            yield container
        finally:
            self._parents.pop()
            content_h = self.y + offset - top
            max_offset = max(0, content_h - (bottom - top))
            clamped = max(0, min(offset, max_offset))
            if clamped != offset:
                shift = offset - clamped
                for child in container.children:
                    _shift(child, shift)
                self._scroll[rid] = clamped
            container.scrollable = max_offset > 0
            container.style["max_offset"] = max_offset
            scroll_state = self._scroll

            def on_scroll(dy: int, rid: str = rid, max_offset: int = max_offset) -> None:
                scroll_state[rid] = max(0, min(max_offset, scroll_state.get(rid, 0) + dy))

            container.on_scroll = on_scroll if max_offset > 0 else None
            self.y = bottom

    # overlays ----------------------------------------------------------------------------------
    def fab(
        self, desc: str, on_click: Handler, *, icon: str = "plus", func: str | None = None, rid: str = "fab"
    ) -> View:
        size = 168
        x2, y2 = T.WIDTH - T.MARGIN, self.bottom - T.MARGIN
        view = View(
            "fab",
            "android.widget.ImageButton",
            (x2 - size, y2 - size, x2, y2),
            desc=desc,
            rid=self.rid(rid),
            clickable=True,
            focusable=True,
            on_click=on_click,
            func=func,
            style={"icon": icon},
        )
        self.overlays.append(view)
        return view

    def dialog(
        self,
        title: str,
        *,
        message: str = "",
        items: list[tuple[str, Handler, str | None]] = (),
        buttons: list[tuple[str, Handler, str | None]] = (),
        fields: list[dict] = (),
        choice: int | None = None,
    ) -> View:
        """A centred dialog card over a scrim: optional message, list items (single choice when
        ``choice`` is given), inline fields (dicts of ``field`` kwargs) and buttons at the bottom."""
        pad = 60
        body_h = (
            140 + (120 if message else 0) + 140 * len(items) + 190 * len(fields) + (150 if buttons else 0)
        )
        top = max(T.STATUS_H + 40, (T.STATUS_H + self.bottom - body_h) // 2)
        card = View(
            "dialog",
            "android.widget.FrameLayout",
            (pad, top, T.WIDTH - pad, top + body_h),
            rid="android:id/content",
        )
        card.children.append(
            View(
                "text",
                "android.widget.TextView",
                (pad + 56, top + 30, T.WIDTH - pad - 56, top + 130),
                text=title,
                rid="android:id/alertTitle",
                style={"size": T.BODY + 4, "bold": True},
            )
        )
        y = top + 140
        if message:
            card.children.append(
                View(
                    "text",
                    "android.widget.TextView",
                    (pad + 56, y, T.WIDTH - pad - 56, y + 110),
                    text=message,
                    rid="android:id/message",
                    style={"size": T.SMALL, "color": T.TEXT2},
                )
            )
            y += 120
        for i, (text, handler, func) in enumerate(items):
            kind = "radio" if choice is not None else "menuitem"
            card.children.append(
                View(
                    kind,
                    "android.widget.CheckedTextView" if choice is not None else "android.widget.TextView",
                    (pad, y, T.WIDTH - pad, y + 140),
                    text=text,
                    rid="android:id/text1",
                    clickable=True,
                    focusable=True,
                    checkable=choice is not None,
                    checked=choice == i,
                    on_click=handler,
                    func=func,
                )
            )
            y += 140
        saved_y, saved_parents = self.y, self._parents
        self._parents = [card]
        self.y = y - 40
        for spec in fields:
            self.field(**spec)
        self._parents, self.y = saved_parents, saved_y
        y += 190 * len(fields)
        if buttons:
            x2 = T.WIDTH - pad - 40
            for text, handler, func in reversed(buttons):
                w = T.text_width(text.upper(), T.SMALL) + 64
                card.children.append(
                    View(
                        "button",
                        "android.widget.Button",
                        (x2 - w, y + 20, x2, y + 130),
                        text=text.upper(),
                        rid=f"android:id/button{len(card.children)}",
                        clickable=True,
                        focusable=True,
                        on_click=handler,
                        func=func,
                        style={"variant": "text"},
                    )
                )
                x2 -= w + 16
        self.overlays.append(View("scrim", "android.view.View", (0, 0, T.WIDTH, T.HEIGHT), children=[card]))
        return card

    def menu(self, items: list[tuple[str, Handler, str | None]]) -> View:
        """An overflow popup menu anchored at the top right."""
        w = max(T.text_width(t, T.BODY) for t, _, _ in items) + 140
        w = max(w, 420)
        top = T.STATUS_H + 20
        popup = View(
            "menu", "android.widget.ListView", (T.WIDTH - 24 - w, top, T.WIDTH - 24, top + 140 * len(items))
        )
        for i, (text, handler, func) in enumerate(items):
            y = top + 140 * i
            popup.children.append(
                View(
                    "menuitem",
                    "android.widget.TextView",
                    (T.WIDTH - 24 - w, y, T.WIDTH - 24, y + 140),
                    text=text,
                    rid="android:id/title",
                    clickable=True,
                    focusable=True,
                    on_click=handler,
                    func=func,
                )
            )
        self.overlays.append(
            View(
                "popup_layer",
                "android.widget.FrameLayout",
                (0, 0, T.WIDTH, T.HEIGHT),
                children=[popup],
                style={"transparent": True},
            )
        )
        return popup


def _shift(view: View, dy: int) -> None:
    x1, y1, x2, y2 = view.rect
    view.rect = (x1, y1 + dy, x2, y2 + dy)
    for child in view.children:
        _shift(child, dy)
