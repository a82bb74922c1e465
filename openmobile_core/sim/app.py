"""How a simulated app is declared: its identity and screen templates (read from the app's template
data file) with their functionalities, its screens, seed and checkers, and the ``Ctx`` a screen builds
its views and handlers with."""

from __future__ import annotations

import functools
import json
import random
import sys
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, ClassVar, Literal, Protocol, get_args

from openmobile_core.sim.views import UI, Entry
from openmobile_core.sim.vocab import CheckerSpec, EntityKind

FunctionalityType = Literal["functionality", "data"]
ScreenKind = Literal[
    "home", "list", "detail", "form", "dialog", "menu", "picker", "settings", "search", "tabs", "grid"
]


@dataclass(frozen=True, slots=True)
class FunctionalitySpec:
    """One thing a user can do (``functionality``) or see as their content (``data``) on a screen."""

    id: str
    label: str
    description: str
    type: FunctionalityType = "functionality"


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


@dataclass(frozen=True, slots=True)
class Template:
    """A template's metadata as the app's data file declares it (``funcs``: local id, label,
    description, type)."""

    title: str
    kind: ScreenKind
    activity: str | None
    overlay: bool
    funcs: tuple[tuple[str, str, str, str], ...]


_KINDS = frozenset(get_args(ScreenKind))
_REQUIRED = ("title", "kind", "funcs")
_OPTIONAL = ("activity", "overlay")
_TYPES = frozenset(get_args(FunctionalityType))


APP_ENTRY = "app"
_IDENTITY_REQUIRED = ("package", "key", "label")
_IDENTITY_OPTIONAL = ("launch_screen", "main_activity", "icon_color")


@functools.cache
def _read(path: Path) -> dict[str, Any]:
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot read the screen templates: {exc}") from exc
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: expected an object of templates keyed by template id")
    return raw


@functools.cache
def load_templates(path: Path) -> dict[str, Template]:
    """The templates of one data file, keyed by template id, in the file's order (checked: a bad
    file is a ``ValueError`` naming the file and the template); the ``"app"`` entry is no template."""
    return {id: _template(path, id, spec) for id, spec in _read(path).items() if id != APP_ENTRY}


@functools.cache
def load_identity(path: Path) -> dict[str, Any]:
    """The app's identity the data file's ``"app"`` entry declares (package, key, label and optional
    launch screen, main activity, icon colour), checked; empty when the file has none."""
    spec = _read(path).get(APP_ENTRY)
    if spec is None:
        return {}
    where = f"{path}: the {APP_ENTRY!r} entry"
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: expected an object")
    unknown = sorted(set(spec) - {*_IDENTITY_REQUIRED, *_IDENTITY_OPTIONAL})
    missing = [k for k in _IDENTITY_REQUIRED if k not in spec]
    if unknown or missing:
        raise ValueError(f"{where}: unknown keys {unknown}, missing keys {missing}")
    if not all(isinstance(v, str) for k, v in spec.items() if k != "icon_color"):
        raise ValueError(f"{where}: {', '.join(k for k in spec if k != 'icon_color')} must be strings")
    identity = dict(spec)
    if "icon_color" in spec:
        colour = spec["icon_color"]
        ok = isinstance(colour, list) and len(colour) == 3
        if not ok or not all(isinstance(c, int) and 0 <= c <= 255 for c in colour):
            raise ValueError(f"{where}: icon_color must be [red, green, blue] in 0-255, not {colour!r}")
        identity["icon_color"] = tuple(colour)
    return identity


def _template(path: Path, id: str, spec: Any) -> Template:
    where = f"{path}: template {id!r}"
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: expected an object")
    unknown = sorted(set(spec) - {*_REQUIRED, *_OPTIONAL})
    missing = [k for k in _REQUIRED if k not in spec]
    if unknown or missing:
        raise ValueError(f"{where}: unknown keys {unknown}, missing keys {missing}")
    if not isinstance(spec["kind"], str) or spec["kind"] not in _KINDS:
        raise ValueError(f"{where}: kind {spec['kind']!r} is not one of {sorted(_KINDS)}")
    if not isinstance(spec["title"], str) or not isinstance(spec.get("activity", ""), str):
        raise ValueError(f"{where}: title and activity must be strings")
    if not isinstance(spec.get("overlay", False), bool):
        raise ValueError(f"{where}: overlay must be true or false")
    funcs = []
    for f in spec["funcs"] if isinstance(spec["funcs"], list) else [None]:
        ok = isinstance(f, list) and len(f) in (3, 4) and all(isinstance(x, str) for x in f)
        if not ok or (len(f) == 4 and f[3] not in _TYPES):
            raise ValueError(f"{where}: a functionality is [id, label, description, type?], not {f!r}")
        funcs.append((f[0], f[1], f[2], f[3] if len(f) == 4 else "functionality"))
    if len({f[0] for f in funcs}) != len(funcs):
        raise ValueError(f"{where}: a functionality id is declared twice")
    return Template(
        spec["title"], spec["kind"], spec.get("activity"), spec.get("overlay", False), tuple(funcs)
    )


class App:
    """Base class of a simulated app. Its identity (package, key, label, launch screen, main
    activity, icon colour) comes from the ``"app"`` entry of ``templates_file`` (next to the module
    defining the subclass), or else from the class attributes; each template's title, kind, activity,
    overlay and functionalities come from the same file, which must declare exactly the screens
    registered. A subclass lists ``SCREENS`` (functions ``(app) -> None`` registering one screen
    each, in catalog order), ``seed_state(rng, now)`` (its fresh data), ``CHECKERS`` and
    ``ENTITIES``; or it overrides ``register``, ``initial_state``, ``vocabulary``, ``entity_kinds``."""

    package: str = ""
    key: str = ""
    label: str = ""
    launch_screen: str = "main"
    main_activity: str = ".MainActivity"
    icon_color: tuple[int, int, int] = (26, 115, 232)
    templates_file: ClassVar[str] = "templates.json"
    SCREENS: ClassVar[tuple[Callable[[App], None], ...]] = ()
    seed_state: ClassVar[Callable[[random.Random, datetime], Any] | None] = None
    CHECKERS: ClassVar[tuple[CheckerSpec, ...]] = ()
    ENTITIES: ClassVar[tuple[EntityKind, ...]] = ()

    def __init__(self) -> None:
        self.screens: dict[str, ScreenDef] = {}
        for name, value in load_identity(self.templates_path()).items():
            setattr(self, name, value)
        self.templates = load_templates(self.templates_path())
        self.register()
        unused = [id for id in self.templates if id not in self.screens]
        if unused:
            raise ValueError(f"{self.templates_path()}: no screen registers the templates {unused}")

    def templates_path(self) -> Path:
        """The data file of this app's templates (beside the module that defines the app class)."""
        module = sys.modules[type(self).__module__].__file__
        return Path(module or ".").resolve().parent / self.templates_file

    def register(self) -> None:
        """Declare the app's screens (called once from ``__init__``): each of ``SCREENS`` in order."""
        for screen in self.SCREENS:
            screen(self)

    def initial_state(self, rng: random.Random, now: datetime) -> Any:
        """Fresh app data drawn from ``rng`` (seeded per phone, app and session): ``seed_state``'s,
        None for an app with no data of its own."""
        seed = type(self).seed_state  # read off the class: a plain function, not a bound method
        return None if seed is None else seed(rng, now)

    def template(self, id: str) -> Template:
        """The data-file template ``id`` (a screen with no template there is an error)."""
        if id not in self.templates:
            raise ValueError(f"{self.templates_path()}: no template {id!r} for the screen of {self.key}")
        return self.templates[id]

    def screen(
        self, id: str, *, state_key: Callable[[Ctx], str] | None = None
    ) -> Callable[[Callable[[Ctx], None]], Callable[[Ctx], None]]:
        """Register the screen of template ``id``: ``build`` lays it out, ``state_key`` names its
        salient visual state; the rest of the ``ScreenDef`` comes from the template data file."""
        template = self.template(id)

        def wrap(build: Callable[[Ctx], None]) -> Callable[[Ctx], None]:
            self.screens[id] = ScreenDef(
                app=self.key,
                id=id,
                title=template.title,
                kind=template.kind,
                activity=template.activity or self.main_activity,
                overlay=template.overlay,
                build=build,
                state_key=state_key,
                functionalities=tuple(
                    FunctionalitySpec(f"{self.key}.{id}.{local}", label, description, type)  # type: ignore[arg-type]
                    for local, label, description, type in template.funcs
                ),
            )
            return build

        return wrap

    def vocabulary(self) -> tuple[CheckerSpec, ...]:
        """The app's checkers: named pure predicates ``fn(state, *args) -> bool`` with typed parameters."""
        return self.CHECKERS

    def entity_kinds(self) -> tuple[EntityKind, ...]:
        """The kinds of entity (contacts, files, alarms …) checkers name, and how to list them."""
        return self.ENTITIES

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

    def label(self, local: str) -> str:
        """The label of the functionality ``local`` declared on this screen (a button's text)."""
        full = self.f(local)
        return next(f.label for f in self.screen.functionalities if f.id == full)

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
