"""How a simulated app is declared: typed state, screen templates with their functionalities, and the
``Ctx`` a screen builds its views and handlers with."""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from typing import Any, Literal, Protocol

from openmobile_core.sim.views import UI, Entry
from openmobile_core.sim.vocab import CheckerSpec, EntityKind

ScreenKind = Literal[
    "home", "list", "detail", "form", "dialog", "menu", "picker", "settings", "search", "tabs", "grid"
]


@dataclass(frozen=True, slots=True)
class FunctionalitySpec:
    """One thing a user can do (``functionality``) or see as their content (``data``) on a screen."""

    id: str
    label: str
    description: str
    type: Literal["functionality", "data"] = "functionality"


@dataclass(frozen=True, slots=True)
class ScreenDef:
    """A screen template: ``build`` lays out views; ``state_key`` names its salient visual state."""

    app: str
    id: str
    title: str
    kind: ScreenKind
    activity: str
    overlay: bool
    build: Callable[[Ctx], None]
    state_key: Callable[[Ctx], str] | None
    functionalities: tuple[FunctionalitySpec, ...]

    @property
    def template_id(self) -> str:
        return f"{self.app}.{self.id}"


class App:
    """Base class of a simulated app. Subclasses set the class attributes, implement ``initial_state``
    and register screens with the ``screen`` decorator on their instance in ``__init__``."""

    package: str = ""
    key: str = ""
    label: str = ""
    launch_screen: str = "main"
    main_activity: str = ".MainActivity"
    icon_color: tuple[int, int, int] = (26, 115, 232)

    def __init__(self) -> None:
        self.screens: dict[str, ScreenDef] = {}
        self.register()

    def register(self) -> None:
        """Declare the app's screens (called once from ``__init__``)."""
        raise NotImplementedError

    def initial_state(self, rng: random.Random, now: datetime) -> Any:
        """Fresh app data drawn from ``rng`` (seeded per phone, app and session)."""
        raise NotImplementedError

    def screen(
        self,
        id: str,
        *,
        title: str,
        kind: ScreenKind,
        funcs: list[tuple[str, str, str] | tuple[str, str, str, str]],
        activity: str | None = None,
        overlay: bool = False,
        state_key: Callable[[Ctx], str] | None = None,
    ) -> Callable[[Callable[[Ctx], None]], Callable[[Ctx], None]]:
        """Register a template. ``funcs`` are (local id, label, description[, type]) tuples."""

        def wrap(build: Callable[[Ctx], None]) -> Callable[[Ctx], None]:
            functionalities = tuple(
                FunctionalitySpec(
                    f"{self.key}.{id}.{f[0]}", f[1], f[2], f[3] if len(f) > 3 else "functionality"
                )
                for f in funcs
            )
            self.screens[id] = ScreenDef(
                app=self.key,
                id=id,
                title=title,
                kind=kind,
                activity=activity or self.main_activity,
                overlay=overlay,
                build=build,
                state_key=state_key,
                functionalities=functionalities,  # type: ignore[arg-type]
            )
            return build

        return wrap

    def vocabulary(self) -> tuple[CheckerSpec, ...]:
        """The app's checkers: named pure predicates ``fn(state, *args) -> bool`` with typed parameters."""
        return ()

    def entity_kinds(self) -> tuple[EntityKind, ...]:
        """The kinds of entity (contacts, files, alarms …) checkers name, and how to list them."""
        return ()

    def checkers(self) -> dict[str, Callable[..., bool]]:
        """The vocabulary's predicates by name (see ``sim.checks``)."""
        return {c.name: c.fn for c in self.vocabulary()}


class PhoneControl(Protocol):
    """What screens may do to the phone they run on (``sim.phone.Phone`` implements it)."""

    apps: dict[str, App]

    def app_state(self, package: str) -> Any: ...
    def now(self) -> datetime: ...
    def entries(self, package: str) -> list[Entry]: ...
    def top_entry(self, package: str) -> Entry | None: ...
    def push(self, package: str, screen: str, **args: Any) -> None: ...
    def pop(self, package: str) -> None: ...
    def pop_to(self, package: str, screen: str) -> None: ...
    def launch(self, package: str) -> None: ...
    def stop(self, package: str) -> None: ...
    def dismiss_system_dialog(self) -> None: ...
    def clipboard(self) -> str: ...
    def set_clipboard(self, text: str) -> None: ...


class Ctx:
    """What a screen's ``build`` sees: its layout helper, app state, stack entry and navigation."""

    def __init__(self, phone: PhoneControl, app: App, screen: ScreenDef, entry: Entry, ui: UI) -> None:
        self.phone = phone
        self.app = app
        self.screen = screen
        self.entry = entry
        self.ui = ui
        self.state = phone.app_state(app.package)
        self._declared = {f.id for f in screen.functionalities}

    # arguments and forms ---------------------------------------------------------------------------
    def arg(self, name: str, default: Any = None) -> Any:
        return self.entry.args.get(name, default)

    def form(self, key: str, default: str = "") -> str:
        return self.entry.form.get(key, default)

    def set_form(self, key: str, value: str) -> None:
        self.entry.form[key] = value

    def set_arg(self, name: str, value: Any) -> None:
        self.entry.args[name] = value

    def focus(self, key: str | None) -> None:
        """Put the cursor in this screen's text field ``key`` (the keyboard comes up); None hides it."""
        self.entry.focus = key

    def f(self, local: str) -> str:
        """The full functionality id for a local name declared on this screen (checked)."""
        full = f"{self.app.key}.{self.screen.id}.{local}"
        if full not in self._declared:
            raise KeyError(f"{full} is not declared on screen {self.screen.template_id}")
        return full

    # navigation ------------------------------------------------------------------------------------
    def push(self, screen: str, **args: Any) -> None:
        self.phone.push(self.app.package, screen, **args)

    def replace(self, screen: str, **args: Any) -> None:
        self.phone.pop(self.app.package)
        self.phone.push(self.app.package, screen, **args)

    def pop(self) -> None:
        self.phone.pop(self.app.package)

    def pop_to(self, screen: str) -> None:
        self.phone.pop_to(self.app.package, screen)

    def pop_while(self, test: Callable[[Entry], bool], *, keep: int = 1) -> None:
        """Pop screens while the top one passes ``test``, always leaving ``keep`` on the stack."""
        while len(stack := self.phone.entries(self.app.package)) > keep and test(stack[-1]):
            self.pop()

    def push_focused(self, screen: str, key: str, **args: Any) -> None:
        """Push ``screen`` with its text field ``key`` focused (the keyboard comes up, as on Android)."""
        self.push(screen, **args)
        top = self.top()
        if top is not None:
            top.focus = key

    # the back stack --------------------------------------------------------------------------------
    def top(self) -> Entry | None:
        """The entry now on top of this app's back stack (after a ``pop``: the screen that was under)."""
        return self.phone.top_entry(self.app.package)

    def entry_below(self) -> Entry | None:
        """The stack entry under this screen's: the form a picker or choice dialog writes into."""
        stack = self.phone.entries(self.app.package)
        i = next((i for i, e in enumerate(stack) if e is self.entry), 0)
        return stack[i - 1] if i > 0 else None

    def set_below(self, name: str, value: Any) -> None:
        """Set the argument ``name`` of the entry under this screen's (a picker filling in its form)."""
        below = self.entry_below()
        if below is not None:
            below.args[name] = value

    def back(self) -> Callable[[], None]:
        """A handler that pops this screen (for 'Navigate up' and Cancel buttons)."""
        return self.pop

    def now(self) -> datetime:
        return self.phone.now()

    def go(self, screen: str, **args: Any) -> Callable[[], None]:
        """A handler that pushes ``screen`` with ``args``."""
        return lambda: self.push(screen, **args)
