"""Render every screen template of every simulated app to a PNG, plus an HTML and a Markdown index.

Each template is reached directly on a fresh phone: launch its app, then push the template. Templates
that take arguments get them, in this order of preference, from
1. what the app itself pushed: a short seeded exploration of each app records the arguments of every
   ``push`` it makes (so an editor opened from a FAB gets the FAB's arguments);
2. the app's seeded state, by the argument's name (read from ``c.arg("x")`` / ``args["x"]`` in the
   template's source): an attribute of that name on a record (``ssid`` → ``Network.ssid``), or the
   ``id`` of the first record of a list whose field starts like it (``tid`` → ``threads[0].id``);
3. no arguments at all (the template's own defaults).
The first candidate that renders without an empty-state placeholder wins; a template that renders
with none of them is reported in ``Gallery.failures``, never fatal.
"""

from __future__ import annotations

import copy
import dataclasses
import html
import inspect
import random
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from openmobile_core.sim.app import App, ScreenDef
from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.phone import LAUNCHER, SYSTEM, Phone

_ARG_RE = re.compile(r"""(?:\.arg\(|\bargs\.get\(|\bargs\[)\s*["'](\w+)["']""")
_ALIAS_RE = re.compile(r"\b(\w+)\s*=\s*\w+\.entry\.args\b")
EXPLORE_STEPS = 300


@dataclass(frozen=True, slots=True)
class GalleryEntry:
    template_id: str
    package: str
    app_label: str
    title: str
    kind: str
    state_id: str
    args: dict[str, Any]
    path: Path


@dataclass(frozen=True, slots=True)
class GalleryFailure:
    template_id: str
    error: str


class Gallery(list[Path]):
    """The PNG paths written (a plain list of paths), with per-template details and the failures."""

    def __init__(self) -> None:
        super().__init__()
        self.entries: list[GalleryEntry] = []
        self.failures: list[GalleryFailure] = []


def render_gallery(out_dir: str | Path, seed: int = 0, *, apps: list[str] | None = None) -> Gallery:
    """Write ``<out_dir>/<template_id>.png`` for every template that renders, ``index.html`` and
    ``index.md``; return the PNG paths (``.failures`` lists the templates that could not be drawn).
    ``apps`` (packages or keys) limits the gallery to those apps; by default it covers all of them."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    phone = _RecordingPhone(seed)
    fresh = phone.snapshot()
    apps_ = [a for a in (*all_apps(), phone.system) if not apps or a.package in apps or a.key in apps]
    if apps and not apps_:
        raise KeyError(f"no simulated app among {apps}")
    for app in apps_:
        if app.package not in (LAUNCHER, SYSTEM):
            _explore(phone, fresh, app.package, random.Random(f"gallery:{seed}:{app.package}"))
    gallery = Gallery()
    for app in apps_:
        for screen in app.screens.values():
            try:
                entry = _render_one(phone, fresh, app, screen, out)
            except Exception as exc:  # one broken template must not stop the gallery
                gallery.failures.append(GalleryFailure(screen.template_id, _describe(exc)))
                continue
            gallery.append(entry.path)
            gallery.entries.append(entry)
    phone.restore(fresh)
    (out / "index.html").write_text(_html(gallery, apps_, seed), encoding="utf-8")
    (out / "index.md").write_text(_markdown(gallery, apps_, seed), encoding="utf-8")
    return gallery


Stack = list[tuple[str, dict[str, Any]]]  # (screen id, args) from the bottom of an app's back stack


class _RecordingPhone(Phone):
    """A phone that remembers the back stack under the first few pushes of every template."""

    def __init__(self, seed: int) -> None:
        super().__init__(seed=seed)
        self.pushed: dict[tuple[str, str], list[Stack]] = {}

    def push(self, package: str, screen: str, **args: Any) -> None:
        super().push(package, screen, **args)
        stack = [(e.screen, copy.deepcopy(e.args)) for e in self.entries(package)]
        seen = self.pushed.setdefault((package, screen), [])
        if len(seen) < 3 and stack not in seen:
            seen.append(stack)


def _explore(phone: _RecordingPhone, fresh: bytes, package: str, rng: random.Random) -> None:
    """A seeded walk over ``package``'s clickable views (no XML: straight from the view tree)."""
    phone.restore(fresh)
    phone.launch(package)
    words = ["Alice", "Lunch with Sam", "42", "12.50", "notes", "hello"]
    for _ in range(EXPLORE_STEPS):
        try:
            frame = phone.frame()
            if frame.package == SYSTEM:
                phone.dismiss_system_dialog()
                continue
            if frame.package != package:
                phone.launch(package)
                continue
            layers = frame.layers
            base = max((i for i, layer in enumerate(layers) if layer.modal), default=0)
            views = [
                v
                for layer in layers[base:]
                if layer.root.kind != "keyboard"
                for v in layer.root.walk()
                if v.enabled and (v.on_click is not None or v.on_long_click is not None)
            ]
            roll = rng.random()
            if roll < 0.07 or not views:
                phone.press_key("back")
            elif roll < 0.2 and phone.focused_text() is not None:
                phone.type_text(rng.choice(words))
            else:
                v = rng.choice(views)
                x, y = (v.rect[0] + v.rect[2]) // 2, (v.rect[1] + v.rect[3]) // 2
                if v.on_long_click is not None and (v.on_click is None or rng.random() < 0.2):
                    phone.long_press(x, y)
                else:
                    phone.tap(x, y)
        except Exception:  # an app bug met while exploring only costs this walk's remaining steps
            break
    phone.restore(fresh)


def _render_one(phone: _RecordingPhone, fresh: bytes, app: App, screen: ScreenDef, out: Path) -> GalleryEntry:
    phone.restore(fresh)
    state = phone.app_state(app.package) if app.package in phone.apps else None
    recorded = phone.pushed.get((app.package, screen.id), [])
    errors: list[str] = []
    empty: list[Stack] = []
    chosen: tuple[bytes, str, Stack] | None = None
    for stack in _candidates(recorded, screen.id, _arg_names(screen), state):
        chosen = _attempt(phone, fresh, app, screen, stack, errors, skip_empty=empty)
        if chosen is not None:
            break
    for stack in empty if chosen is None else []:  # only placeholders: the first that draws
        chosen = _attempt(phone, fresh, app, screen, stack, errors, skip_empty=None)
        if chosen is not None:
            break
    if chosen is None:
        raise RuntimeError("; ".join(errors) or "no candidate arguments")
    png, state_id, stack = chosen
    path = out / f"{screen.template_id}.png"
    path.write_bytes(png)
    return GalleryEntry(
        screen.template_id, app.package, app.label, screen.title, screen.kind, state_id, stack[-1][1], path
    )


def _attempt(
    phone: Phone,
    fresh: bytes,
    app: App,
    screen: ScreenDef,
    stack: Stack,
    errors: list[str],
    *,
    skip_empty: list[Stack] | None,
) -> tuple[bytes, str, Stack] | None:
    """Show and draw one candidate; on an empty-state placeholder, set it aside in ``skip_empty``."""
    phone.restore(fresh)
    try:
        state_id, empty = _show(phone, app, screen, stack)
        if empty and skip_empty is not None:
            skip_empty.append(stack)
            return None
        return phone.screenshot(), state_id, stack  # only a winner pays for the PNG
    except Exception as exc:
        errors.append(f"args {stack[-1][1]}: {_describe(exc)}")
        return None


def _show(phone: Phone, app: App, screen: ScreenDef, stack: Stack) -> tuple[str, bool]:
    """Show ``screen`` on top of ``stack``; return its state id and whether it shows an empty-state
    placeholder (then another candidate may show real content)."""
    if app.package == SYSTEM:
        host = next((p for p in phone.apps if p not in (LAUNCHER, SYSTEM)), LAUNCHER)
        phone.launch(host)
        if screen.id in ("crash", "anr"):
            getattr(phone, screen.id)(host)  # as the fault injector raises them
        else:
            phone.show_system_dialog(screen.id, host, stack[-1][1])
    else:
        phone.launch(app.package)
        for i, (screen_id, args) in enumerate(stack):
            if i == 0 and screen_id == app.launch_screen and (not args or len(stack) > 1):
                continue  # launch() put it there
            Phone.push(phone, app.package, screen_id, **copy.deepcopy(args))
    frame = phone.frame()
    if frame.screen.template_id != screen.template_id:
        raise RuntimeError(f"landed on {frame.state_id} instead")
    phone.hierarchy()  # must serialise too
    empty = any(v.rid.endswith(":id/empty") for layer in frame.layers for v in layer.root.walk())
    return frame.state_id, empty


def _arg_names(screen: ScreenDef) -> list[str]:
    """Argument names a template reads: ``c.arg("x")``, ``args["x"]``, ``a.get("x")`` with ``a = c.entry.args``,
    in its build and state key and in the functions they reach (see ``_reached``)."""
    names: list[str] = []
    for fn in _reached([screen.build, screen.state_key]):
        try:
            source = inspect.getsource(fn)
        except (OSError, TypeError):
            continue
        found = _ARG_RE.findall(source)
        for alias in _ALIAS_RE.findall(source):
            found += re.findall(rf"""\b{alias}(?:\.get\(|\[)\s*["'](\w+)["']""", source)
        for name in found:
            if name not in names:
                names.append(name)
    return names


def _reached(fns: list[Any]) -> list[Any]:
    """``fns`` and, depth first, the functions they close over (the callbacks handed to a shared screen
    pattern, also inside lists and tuples) or call by name from their own module (an app's helpers)."""
    out: list[Any] = []
    todo = [fn for fn in fns if inspect.isfunction(fn)]
    while todo:
        fn = todo.pop(0)
        if fn in out:
            continue
        out.append(fn)
        cells = [f for cell in fn.__closure__ or () for f in _functions_in(_contents(cell))]
        named = [fn.__globals__.get(name) for name in fn.__code__.co_names]
        todo[:0] = [
            f
            for f in (*cells, *named)
            if inspect.isfunction(f) and (f in cells or f.__module__ == fn.__module__)
        ]
    return out


def _functions_in(value: Any, depth: int = 0) -> list[Any]:
    """``value`` if it is a function, else the functions in it if it is a list or tuple (menu items)."""
    if inspect.isfunction(value):
        return [value]
    if isinstance(value, list | tuple) and depth < 3:
        return [f for item in value for f in _functions_in(item, depth + 1)]
    return []


def _contents(cell: Any) -> Any:
    try:
        return cell.cell_contents
    except ValueError:  # a cell not filled yet
        return None


def _candidates(recorded: list[Stack], screen_id: str, names: list[str], state: Any) -> Iterator[Stack]:
    """Back stacks to try, best guess first: as the app built them, then the template alone with
    arguments from the state, then with none."""
    strong = {n: v for n in names if (v := _strong(n, state)) is not None}
    weak = {**{n: v for n in names if (v := _weak(n, state)) is not None}, **strong}
    seen: list[Stack] = []
    for stack in (*recorded, [(screen_id, strong)], [(screen_id, weak)], [(screen_id, {})]):
        if stack not in seen:
            seen.append(stack)
            yield stack


def _strong(name: str, state: Any) -> Any:
    for field_name, value in _walk(state):
        if field_name == name and isinstance(value, str | int | float | bool):
            return value
    if name.endswith("id"):
        prefix = name[:-2].rstrip("_")
        for field_name, value in _walk(state):
            if isinstance(value, list) and value and field_name.startswith(prefix):
                rid = getattr(value[0], "id", None)
                if rid is not None:
                    return rid
    return None


def _weak(name: str, state: Any) -> Any:
    for field_name, value in _walk(state):
        if isinstance(value, list) and value and field_name.startswith(name.removesuffix("id")):
            return 0  # an index into the list
    for _, value in _walk(state):
        if isinstance(value, list) and value and isinstance(value[0], str):
            return value[0]
    return None


def _walk(obj: Any, name: str = "", depth: int = 0) -> Iterator[tuple[str, Any]]:
    """(field name, value) pairs of ``obj``'s dataclass fields, lists and dicts, depth first, in order."""
    if depth > 6:
        return
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            yield f.name, value
            yield from _walk(value, f.name, depth + 1)
    elif isinstance(obj, list | tuple):
        for item in obj[:3]:
            yield from _walk(item, name, depth + 1)
    elif isinstance(obj, dict):
        for key in list(obj)[:20]:
            if isinstance(key, str):
                yield key, obj[key]
                yield from _walk(obj[key], key, depth + 1)


def _describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"[:300]


# index pages ----------------------------------------------------------------------------------------
def _grouped(gallery: Gallery, apps: list[App]) -> list[tuple[App, list[GalleryEntry]]]:
    return [(a, [e for e in gallery.entries if e.package == a.package]) for a in apps]


def _html(gallery: Gallery, apps: list[App], seed: int) -> str:
    esc = html.escape
    parts = [
        "<!doctype html>",
        '<html><head><meta charset="utf-8"><title>Simulated phone gallery</title><style>',
        "body{font-family:sans-serif;margin:24px} .grid{display:grid;"
        "grid-template-columns:repeat(auto-fill,minmax(200px,1fr));gap:16px}"
        "figure{margin:0} img{width:100%;border:1px solid #ccc;border-radius:8px}"
        "figcaption{font-size:12px;color:#444} .fail{color:#b00}",
        "</style></head><body>",
        f"<h1>Simulated phone gallery</h1><p>seed {seed}: {len(gallery)} templates rendered, "
        f"{len(gallery.failures)} failed.</p>",
    ]
    for app, entries in _grouped(gallery, apps):
        if not entries:
            continue
        parts.append(f"<h2>{esc(app.label)} <small>{esc(app.package)}</small></h2><div class=grid>")
        for e in entries:
            parts.append(
                f'<figure><img loading="lazy" src="{esc(e.path.name)}" alt="{esc(e.template_id)}">'
                f"<figcaption><b>{esc(e.template_id)}</b> — {esc(e.title)} ({esc(e.kind)})"
                f"<br>{esc(e.state_id)}</figcaption></figure>"
            )
        parts.append("</div>")
    if gallery.failures:
        parts.append("<h2 class=fail>Not rendered</h2><ul>")
        parts += [f"<li><b>{esc(f.template_id)}</b>: {esc(f.error)}</li>" for f in gallery.failures]
        parts.append("</ul>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _markdown(gallery: Gallery, apps: list[App], seed: int) -> str:
    lines = [
        "# Simulated phone gallery",
        "",
        f"Seed {seed}: {len(gallery)} templates rendered, {len(gallery.failures)} failed.",
    ]
    cols = 4
    for app, entries in _grouped(gallery, apps):
        if not entries:
            continue
        lines += ["", f"## {app.label} (`{app.package}`)", "", "|" + " |" * cols, "|" + "---|" * cols]
        for i in range(0, len(entries), cols):
            cells = [
                f'<img src="{e.path.name}" width="200"><br>`{e.template_id}` {e.title}'
                for e in entries[i : i + cols]
            ]
            cells += [""] * (cols - len(cells))
            lines.append("| " + " | ".join(cells) + " |")
    if gallery.failures:
        lines += ["", "## Not rendered", ""]
        lines += [f"- `{f.template_id}`: {f.error}" for f in gallery.failures]
    return "\n".join(lines) + "\n"
