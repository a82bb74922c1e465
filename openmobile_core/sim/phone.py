"""The simulated phone: back stacks per app, launcher, keyboard, system dialogs, clock, input dispatch.

Every observation is composed from the current state (views are rebuilt, never stored), so a
snapshot is just a copy of ``PhoneState`` and the same seed plus the same inputs always yields the
same pixels and XML.
"""

from __future__ import annotations

import pickle
import random
from datetime import datetime, timedelta
from typing import Any

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.hits import clip, inside, view_at
from openmobile_core.sim.records import LAUNCHER, START_TIME, SYSTEM, Frame, Layer, PhoneState
from openmobile_core.sim.render import render_png
from openmobile_core.sim.system import SystemApp
from openmobile_core.sim.views import UI, Entry, View
from openmobile_core.sim.xmldump import dump

__all__ = ["LAUNCHER", "START_TIME", "SYSTEM", "Frame", "Layer", "Phone", "PhoneState"]

SECONDS_PER_INPUT = 5


class Phone:
    """One independent simulated phone with its own state and seed."""

    def __init__(self, seed: int = 0, apps: list[App] | None = None) -> None:
        app_list = apps if apps is not None else all_apps()
        self.apps: dict[str, App] = {a.package: a for a in app_list}
        self.system = SystemApp()
        self.apps.setdefault(self.system.package, self.system)
        if LAUNCHER not in self.apps:
            raise ValueError("the app list must include the launcher")
        self.s = self._fresh_state(seed)
        self._frame: Frame | None = None

    # state -----------------------------------------------------------------------------------------
    def _fresh_state(self, seed: int) -> PhoneState:
        states = {pkg: app.initial_state(_rng(seed, pkg, 0), START_TIME) for pkg, app in self.apps.items()}
        return PhoneState(seed=seed, apps=states, stacks={pkg: [] for pkg in self.apps})

    def app_state(self, package: str) -> Any:
        return self.s.apps[package]

    def reset_app(self, package: str, seed: int) -> None:
        """Fresh data for ``package`` drawn from ``seed`` and a closed app (its next launch starts cold)."""
        app = self._app(package)
        self.s.apps[package] = app.initial_state(_rng(self.s.seed, package, seed), self.s.clock)
        self.s.stacks[package] = []
        self._dirty()

    def snapshot(self) -> bytes:
        return pickle.dumps(self.s, protocol=pickle.HIGHEST_PROTOCOL)

    def restore(self, token: bytes) -> None:
        self.s = pickle.loads(token)
        self._dirty()

    def now(self) -> datetime:
        return self.s.clock

    def entries(self, package: str) -> list[Entry]:
        """``package``'s back stack, bottom first (a new list; the entries are the live ones)."""
        return list(self.s.stacks[package])

    def top_entry(self, package: str) -> Entry | None:
        stack = self.s.stacks[package]
        return stack[-1] if stack else None

    def clipboard(self) -> str:
        return self.s.clipboard

    def foreground_package(self) -> str:
        """The app in front (without composing the screen, unlike ``foreground``)."""
        return self.s.foreground

    def running_packages(self) -> list[str]:
        """Apps with a back stack, plus the one in front."""
        running = [p for p, stack in self.s.stacks.items() if stack]
        return running if self.s.foreground in running else [*running, self.s.foreground]

    def set_app_state(self, package: str, state: object) -> None:
        """Replace an app's data (restoring an app-data copy); the next frame shows it."""
        self._app(package)
        self.s.apps[package] = state
        self._dirty()

    def set_clipboard(self, text: str) -> None:
        self.s.clipboard = text

    def _dirty(self) -> None:
        self._frame = None

    def _tick(self) -> None:
        self.s.inputs += 1
        self.s.clock += timedelta(seconds=SECONDS_PER_INPUT)
        self._dirty()

    def _app(self, package: str) -> App:
        try:
            return self.apps[package]
        except KeyError:
            raise KeyError(f"no such app on the simulated phone: {package}") from None

    # navigation --------------------------------------------------------------------------------------
    def push(self, package: str, screen: str, **args: Any) -> None:
        if screen not in self._app(package).screens:
            raise KeyError(f"{package} has no screen {screen!r}")
        stack = self.s.stacks[package]
        if stack:
            stack[-1].focus = None
        stack.append(Entry(screen, dict(args)))
        self._dirty()

    def pop(self, package: str) -> None:
        stack = self.s.stacks[package]
        if stack:
            stack.pop()
        if not stack and self.s.foreground == package:
            self.s.foreground = LAUNCHER
        self._dirty()

    def pop_to(self, package: str, screen: str) -> None:
        stack = self.s.stacks[package]
        while stack and stack[-1].screen != screen:
            stack.pop()
        if not stack:
            self.push(package, self._app(package).launch_screen)
        self._dirty()

    def launch(self, package: str) -> None:
        app = self._app(package)
        self.s.system_dialog = None
        if not self.s.stacks[package]:
            self.s.stacks[package] = [Entry(app.launch_screen)]
        self.s.foreground = package
        if package != LAUNCHER:
            if package in self.s.recents:
                self.s.recents.remove(package)
            self.s.recents.insert(0, package)
        self._dirty()

    def stop(self, package: str) -> None:
        self._app(package)
        self.s.stacks[package] = []
        if self.s.foreground == package:
            self.s.foreground = LAUNCHER
        self._dirty()

    def crash(self, package: str | None = None) -> None:
        """The foreground app dies: back to the launcher under a 'keeps stopping' dialog."""
        package = package or self.s.foreground
        if package in (LAUNCHER, SYSTEM):
            return
        self.stop(package)
        self.show_system_dialog("crash", package)

    def anr(self, package: str | None = None) -> None:
        """The foreground app stops responding: an 'isn't responding' dialog over it."""
        package = package or self.s.foreground
        if package in (LAUNCHER, SYSTEM):
            return
        self.show_system_dialog("anr", package)

    def show_system_dialog(self, screen: str, package: str, args: dict[str, Any] | None = None) -> None:
        """Raise the system screen ``screen`` over everything on behalf of ``package``: its args are
        the app's label and package, then ``args``."""
        self.s.system_dialog = Entry(
            screen, {"app": self.apps[package].label, "package": package, **(args or {})}
        )
        self.s.system_dialog_app = package
        self._dirty()

    def dismiss_system_dialog(self) -> None:
        self.s.system_dialog = None
        self._dirty()

    def foreground(self) -> tuple[str, str]:
        frame = self.frame()
        return frame.package, frame.activity

    # composition ---------------------------------------------------------------------------------------
    def frame(self) -> Frame:
        if self._frame is None:
            self._frame = self._compose()
        return self._frame

    def _compose(self) -> Frame:
        package = self.s.foreground
        app = self._app(package)
        stack = self.s.stacks[package]
        if not stack:
            stack.append(Entry(app.launch_screen))
        base = max(i for i, e in enumerate(stack) if not app.screens[e.screen].overlay)
        top_entry = stack[-1]
        keyboard = top_entry.focus is not None and self.s.system_dialog is None
        bottom = T.HEIGHT - T.KEYBOARD_H if keyboard else T.CONTENT_BOTTOM
        layers: list[Layer] = []
        top_ui: UI | None = None
        for entry in stack[base:]:
            screen = app.screens[entry.screen]
            ui = UI(package, entry, bottom=bottom)
            screen.build(Ctx(self, app, screen, entry, ui))
            if screen.overlay:
                for overlay in ui.overlays:
                    layers.append(
                        Layer(overlay, package, modal=True, dismiss=self._popper(package), screen=screen)
                    )
            else:
                ui.root.children.extend(ui.overlays)
                clip(ui.root, (0, 0, T.WIDTH, T.HEIGHT))
                layers.append(Layer(ui.root, package, screen=screen))
            top_ui = ui
        assert top_ui is not None
        if keyboard and top_entry.focus not in top_ui.fields:
            top_entry.focus = None
            return self._compose()
        top_screen = app.screens[top_entry.screen]
        state_key = (
            top_screen.state_key(Ctx(self, app, top_screen, top_entry, top_ui))
            if top_screen.state_key
            else ""
        )
        state_id = (
            top_screen.template_id + (f"#{state_key}" if state_key else "") + ("+kbd" if keyboard else "")
        )
        screen_for_gt = top_screen
        activity = top_screen.activity
        fg_package = package
        if self.s.system_dialog is not None:
            sys_entry = self.s.system_dialog
            sys_screen = self.system.screens[sys_entry.screen]
            ui = UI(SYSTEM, sys_entry)
            sys_screen.build(Ctx(self, self.system, sys_screen, sys_entry, ui))
            for overlay in ui.overlays:
                layers.append(Layer(overlay, SYSTEM, modal=True, dismiss=None, screen=sys_screen))
            state_id = sys_screen.template_id
            screen_for_gt = sys_screen
        if keyboard:
            kb = View(
                "keyboard",
                "android.inputmethodservice.KeyboardView",
                (0, T.HEIGHT - T.KEYBOARD_H, T.WIDTH, T.HEIGHT),
                desc="Keyboard",
            )
            layers.insert(
                len(layers) if self.s.system_dialog is None else len(layers) - 1,
                Layer(kb, "com.google.android.inputmethod.latin", modal=False),
            )
        top_views = layers[-1].root.walk()
        funcs = tuple(sorted({v.func for v in top_views if v.func}))
        if len(layers) > 1 and not layers[-1].modal:
            funcs = tuple(
                sorted(set(funcs) | {v.func for layer in layers for v in layer.root.walk() if v.func})
            )
        return Frame(
            layers=layers,
            keyboard=keyboard,
            package=fg_package,
            activity=f"{fg_package}/{activity}" if activity.startswith(".") else activity,
            screen=screen_for_gt,
            state_id=state_id,
            functionality_ids=funcs,
            dark=bool(getattr(self.s.apps.get("com.android.settings"), "dark_theme", False)),
        )

    def _popper(self, package: str):
        return lambda: self.pop(package)

    # input -----------------------------------------------------------------------------------------------
    def tap(self, x: int, y: int) -> None:
        self._dispatch(x, y, long=False)

    def long_press(self, x: int, y: int) -> None:
        self._dispatch(x, y, long=True)

    def _dispatch(self, x: int, y: int, *, long: bool) -> None:
        frame = self.frame()
        self._tick()
        for layer in reversed(frame.layers):
            if layer.root.kind == "keyboard":
                if inside(layer.root.rect, x, y):
                    return  # keys are not modelled; typing goes through type_text
                continue
            hit = view_at(layer.root, x, y, long=long)
            if hit is not None:
                handler = hit.on_long_click if long else hit.on_click
                if handler is not None:
                    handler()
                self._dirty()
                return
            if layer.modal:
                card_hit = any(inside(v.rect, x, y) for v in layer.root.children)
                if not card_hit and layer.dismiss is not None and not long:
                    layer.dismiss()
                return

    def swipe(self, x1: int, y1: int, x2: int, y2: int) -> None:
        frame = self.frame()
        self._tick()
        dy = y1 - y2
        if abs(dy) < 40 or abs(x2 - x1) > abs(dy):
            return
        for layer in reversed(frame.layers):
            target = None
            for view in layer.root.walk():
                if view.on_scroll is not None and inside(view.rect, x1, y1):
                    target = view
            if target is not None:
                target.on_scroll(dy)  # type: ignore[misc]
                self._dirty()
                return
            if layer.modal:
                return

    def type_text(self, text: str) -> None:
        self.frame()
        self._tick()
        entry = self._top_entry()
        if entry is None or entry.focus is None or self.s.system_dialog is not None:
            return
        entry.form[entry.focus] = entry.form.get(entry.focus, "") + text
        self._dirty()

    def clear_text(self) -> None:
        entry = self._top_entry()
        if entry is not None and entry.focus is not None:
            entry.form[entry.focus] = ""
            self._dirty()

    def focused_text(self) -> str | None:
        entry = self._top_entry()
        if entry is None or entry.focus is None:
            return None
        return entry.form.get(entry.focus, "")

    def _top_entry(self) -> Entry | None:
        stack = self.s.stacks.get(self.s.foreground) or []
        return stack[-1] if stack else None

    def press_key(self, key: str) -> None:
        frame = self.frame()
        self._tick()
        if key == "home":
            entry = self._top_entry()
            if entry is not None:
                entry.focus = None
            self.s.system_dialog = None
            self.s.foreground = LAUNCHER
            self.s.stacks[LAUNCHER] = [Entry(self.apps[LAUNCHER].launch_screen)]
        elif key == "back":
            self._back(frame)
        elif key == "enter":
            self._enter(frame)
        self._dirty()

    def _back(self, frame: Frame) -> None:
        if self.s.system_dialog is not None:
            self.s.system_dialog = None
            return
        entry = self._top_entry()
        if entry is not None and entry.focus is not None:
            entry.focus = None
            return
        if self.s.foreground == LAUNCHER:
            stack = self.s.stacks[LAUNCHER]
            if len(stack) > 1:
                stack.pop()
            return
        self.pop(self.s.foreground)

    def _enter(self, frame: Frame) -> None:
        entry = self._top_entry()
        if entry is None or entry.focus is None:
            return
        app = self.apps[self.s.foreground]
        ui = UI(self.s.foreground, entry)
        screen = app.screens[entry.screen]
        screen.build(Ctx(self, app, screen, entry, ui))
        spec = ui.fields.get(entry.focus)
        if spec is None:
            entry.focus = None
        elif spec["multiline"]:
            entry.form[entry.focus] = entry.form.get(entry.focus, "") + "\n"
        elif spec["on_submit"] is not None:
            spec["on_submit"]()
        else:
            entry.focus = None

    # outputs -----------------------------------------------------------------------------------------------
    def screenshot(self) -> bytes:
        return render_png(self.frame(), self.now())

    def hierarchy(self) -> str:
        return dump(self.frame())


def _rng(seed: int, package: str, session: int) -> random.Random:
    # A string seed is hashed with SHA-512 by random.Random: stable across processes and platforms.
    return random.Random(f"{seed}:{package}:{session}")
