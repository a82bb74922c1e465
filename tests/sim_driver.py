"""One driver for the simulated phone in tests: find elements by label, text, content-desc or id; tap,
long-press and type into them; read an app's state and run its checks."""

from __future__ import annotations

from typing import Any

from openmobile_core.sim import theme as T
from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import Phone
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy


class SimDriver:
    """Drives ``phone`` as a person would, through what its accessibility tree shows.

    ``package`` is the app under test: ``rid="title"`` means ``<package>:id/title``.
    """

    def __init__(self, phone: Phone, package: str) -> None:
        self.phone = phone
        self.package = package

    # -- reading the screen -------------------------------------------------------------------------
    def elements(self) -> list[UIElement]:
        return parse_hierarchy(self.phone.hierarchy())

    def state_id(self) -> str:
        return self.phone.frame().state_id

    def template(self) -> str:
        """The template id of the screen in front (without its visual state)."""
        return self.phone.frame().screen.template_id

    def find_all(
        self,
        label: str | None = None,
        *,
        text: str | None = None,
        desc: str | None = None,
        rid: str | None = None,
        editable: bool | None = None,
    ) -> list[UIElement]:
        """Every element (in drawing order) matching all the given criteria; ``label`` matches the text
        or the content-desc."""
        found = []
        for e in self.elements():
            if label is not None and label not in (e.text, e.content_desc):
                continue
            if text is not None and e.text != text:
                continue
            if desc is not None and e.content_desc != desc:
                continue
            if rid is not None and e.resource_id != f"{self.package}:id/{rid}":
                continue
            if editable is not None and e.is_editable != editable:
                continue
            found.append(e)
        return found

    def find(
        self,
        label: str | None = None,
        *,
        nth: int = 0,
        topmost: bool = False,
        **criteria: Any,
    ) -> UIElement | None:
        """The ``nth`` match in drawing order, or with ``topmost`` the last drawn one (a dialog's item
        rather than the list under it); ``None`` when there is none."""
        hits = self.find_all(label, **criteria)
        if topmost:
            return hits[-1] if hits else None
        return hits[nth] if len(hits) > nth else None

    def get(self, label: str | None = None, **kwargs: Any) -> UIElement:
        """Like ``find`` but fails the test, naming the screen, when nothing matches."""
        e = self.find(label, **kwargs)
        if e is None:
            wanted = label or next((v for v in kwargs.values() if isinstance(v, str)), kwargs)
            raise AssertionError(f"no {wanted!r} on {self.state_id()}")
        return e

    def texts(self, rid: str) -> list[str]:
        return [e.text for e in self.find_all(rid=rid)]

    def content_texts(self, rid: str) -> list[str]:
        """The non-empty texts of ``rid`` in the content area (below the app bar), in drawing order."""
        return [e.text for e in self.find_all(rid=rid) if e.text and e.bounds.top >= T.CONTENT_TOP]

    # -- acting -------------------------------------------------------------------------------------
    def tap(self, label: str | None = None, **kwargs: Any) -> None:
        self.phone.tap(*self.get(label, **kwargs).bounds.center)

    def long_press(self, label: str | None = None, **kwargs: Any) -> None:
        self.phone.long_press(*self.get(label, **kwargs).bounds.center)

    def type_into(self, rid: str, text: str, *, clear: bool = True, submit: bool = False) -> None:
        """Focus the field ``rid``, optionally clear it, type ``text``; ``submit`` presses back after
        (closing the keyboard) as a person finishing a field does."""
        self.phone.tap(*self.get(rid=rid).bounds.center)
        if clear:
            self.phone.clear_text()
        self.phone.type_text(text)
        if submit:
            self.phone.press_key("back")

    # -- app state ----------------------------------------------------------------------------------
    def state(self) -> Any:
        return self.phone.app_state(self.package)

    def check(self, name: str, *args: Any) -> bool:
        return Check(self.package, name, args)(self.phone)
