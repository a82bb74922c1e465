"""Draw a composed frame as a 1080×2400 RGB PNG with Pillow (icons are shapes: no font glyphs needed),
encode it, and keep the encoded frames of recently drawn screens by content.

Over 400 lines on purpose: one drawer per view kind, all in the table that ``_Painter.view`` reads."""

from __future__ import annotations

import functools
import hashlib
import struct
import threading
import zlib
from collections import OrderedDict
from collections.abc import Callable
from datetime import datetime

import numpy as np
from PIL import Image, ImageDraw

from openmobile_core.sim import theme as T
from openmobile_core.sim.icons import draw_icon
from openmobile_core.sim.records import Frame
from openmobile_core.sim.views import View, ViewKind

Color = tuple[int, int, int]

LIGHT: dict[str, Color] = {
    "bg": T.BG,
    "surface": T.SURFACE,
    "text": T.TEXT,
    "text2": T.TEXT2,
    "divider": T.DIVIDER,
    "primary": T.PRIMARY,
    "on_primary": T.ON_PRIMARY,
    "card": (255, 255, 255),
    "kb": T.KEYBOARD_BG,
    "key": T.KEY_BG,
    "off": T.SWITCH_OFF,
    "status": (240, 240, 244),
}
DARK: dict[str, Color] = {
    "bg": (18, 18, 22),
    "surface": (36, 37, 42),
    "text": (236, 236, 240),
    "text2": (170, 172, 180),
    "divider": (60, 62, 68),
    "primary": (138, 180, 248),
    "on_primary": (20, 20, 24),
    "card": (44, 45, 50),
    "kb": (40, 41, 46),
    "key": (70, 72, 78),
    "off": (110, 110, 116),
    "status": (24, 24, 28),
}


class _Painter:
    def __init__(self, img: Image.Image, pal: dict[str, Color]) -> None:
        self.img = img
        self.d = ImageDraw.Draw(img)
        self.pal = pal

    def text(
        self,
        rect,
        text: str,
        size: int,
        color: Color,
        *,
        align: str = "left",
        bold: bool = False,
        valign: str = "center",
    ) -> None:
        if not text:
            return
        x1, y1, x2, y2 = rect
        f = T.font(size)
        lines = text.split("\n")
        line_h = int(size * 1.25)
        max_lines = max(1, (y2 - y1) // line_h)
        lines = lines[:max_lines]
        total = line_h * len(lines)
        y = y1 + ((y2 - y1 - total) // 2 if valign == "center" else 8)
        for line in lines:
            line = _fit(line, size, x2 - x1)
            w = f.getlength(line)
            x = x1 if align == "left" else (x2 - w if align == "right" else x1 + (x2 - x1 - w) / 2)
            self.d.text((x, y), line, font=f, fill=color)
            if bold:
                self.d.text((x + 1, y), line, font=f, fill=color)
            y += line_h

    def icon(self, rect, name: str, color: Color) -> None:
        if draw_icon(self.d, rect, name, color):
            return
        # An unknown icon: its initial in a circle.
        x1, y1, x2, y2 = rect
        cx, cy = (x1 + x2) // 2, (y1 + y2) // 2
        r = min(x2 - x1, y2 - y1) // 4
        self.d.ellipse([cx - r, cy - r, cx + r, cy + r], outline=color, width=5)
        self.text(rect, name[:1].upper(), int(r * 1.2), color, align="center")

    # views ---------------------------------------------------------------------------------------
    def view(self, v: View, ox: int = 0, oy: int = 0) -> None:
        """Draw ``v`` and its subtree; ``(ox, oy)`` is the origin of the image drawn into."""
        container = _CONTAINERS.get(v.kind)
        if container is not None:
            container(self, v, ox, oy)
            return
        draw = _DRAW.get(v.kind)
        if draw is not None:
            x1, y1, x2, y2 = v.full or v.rect
            draw(self, v, (x1 - ox, y1 - oy, x2 - ox, y2 - oy))
        for child in v.children:
            self.view(child, ox, oy)

    def keyboard(self, rect) -> None:
        p = self.pal
        d = self.d
        d.rectangle(rect, fill=p["kb"])
        rows = ["qwertyuiop", "asdfghjkl", "zxcvbnm"]
        key_w, key_h = 100, 150
        y = rect[1] + 40
        for r, letters in enumerate(rows):
            total = len(letters) * key_w + (len(letters) - 1) * 8
            x = (T.WIDTH - total) // 2
            for ch in letters:
                d.rounded_rectangle([x, y, x + key_w, y + key_h], radius=14, fill=p["key"])
                self.text((x, y, x + key_w, y + key_h), ch, T.BODY, p["text"], align="center")
                x += key_w + 8
            y += key_h + 24
            if r == 2:
                break
        d.rounded_rectangle([250, y, 830, y + key_h], radius=14, fill=p["key"])
        d.rounded_rectangle([860, y, 1040, y + key_h], radius=14, fill=p["primary"])
        self.icon((860, y, 1040, y + key_h), "check", p["on_primary"])


def _fit(text: str, size: int, width: int) -> str:
    f = T.font(size)
    if f.getlength(text) <= width:
        return text
    while text and f.getlength(text + "…") > width:
        text = text[:-1]
    return text + "…"


# One drawer per view kind: ``(painter, view, rect in image coordinates)``. Kinds absent from both
# tables (``root``, ``content``, ``group``, ``popup_layer``) are plain containers: only their children
# are drawn.
Rect = tuple[int, int, int, int]


def _scroll(pt: _Painter, v: View, ox: int, oy: int) -> None:
    # A scrolled list draws its children into its own clipped image.
    vx1, vy1, vx2, vy2 = v.rect
    sub = Image.new("RGB", (vx2 - vx1, vy2 - vy1), pt.pal["bg"])
    inner = _Painter(sub, pt.pal)
    for child in v.children:
        inner.view(child, vx1, vy1)
    pt.img.paste(sub, (vx1 - ox, vy1 - oy))


def _appbar(pt: _Painter, v: View, rect: Rect) -> None:
    pt.d.rectangle(rect, fill=pt.pal["bg"] if v.style.get("bg", T.BG) == T.BG else v.style["bg"])


def _row(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    if v.selected:
        d.rectangle(rect, fill=p["surface"])
    if v.style.get("divider"):
        d.line(
            [(rect[0] + T.MARGIN, rect[3] - 1), (rect[2] - T.MARGIN, rect[3] - 1)],
            fill=p["divider"],
            width=2,
        )


def _divider(pt: _Painter, v: View, rect: Rect) -> None:
    pt.d.rectangle(rect, fill=pt.pal["divider"])


def _text(pt: _Painter, v: View, rect: Rect) -> None:
    p = pt.pal
    color = v.style.get("color", T.TEXT)
    color = {T.TEXT: p["text"], T.TEXT2: p["text2"], T.PRIMARY: p["primary"]}.get(color, color)
    pt.text(
        rect,
        v.text,
        v.style.get("size", T.BODY),
        color,
        align=v.style.get("align", "left"),
        bold=v.style.get("bold", False),
    )


def _icon(pt: _Painter, v: View, rect: Rect) -> None:
    pt.icon(rect, v.style.get("icon", v.desc or "?"), pt.pal["text"])


def _switch(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    cy = (rect[1] + rect[3]) // 2
    track = [rect[0] + 10, cy - 26, rect[2] - 10, cy + 26]
    d.rounded_rectangle(track, radius=26, fill=p["primary"] if v.checked else p["off"])
    tx = track[2] - 30 if v.checked else track[0] + 30
    d.ellipse([tx - 34, cy - 34, tx + 34, cy + 34], fill=(255, 255, 255), outline=p["divider"])


def _checkbox(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    cx, cy = (rect[0] + rect[2]) // 2, (rect[1] + rect[3]) // 2
    box = [cx - 30, cy - 30, cx + 30, cy + 30]
    if v.checked:
        d.rounded_rectangle(box, radius=6, fill=p["primary"])
        d.line([(cx - 18, cy), (cx - 5, cy + 14), (cx + 20, cy - 14)], fill=p["on_primary"], width=7)
    else:
        d.rounded_rectangle(box, radius=6, outline=p["text2"], width=5)


def _field(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    focused = v.focused
    d.rounded_rectangle(
        rect, radius=14, outline=p["primary"] if focused else p["text2"], width=5 if focused else 3
    )
    label = v.style.get("label", "")
    if label:
        lw = T.text_width(label, T.TINY) + 20
        d.rectangle([rect[0] + 30, rect[1] - 20, rect[0] + 30 + lw, rect[1] + 20], fill=p["bg"])
        pt.text(
            (rect[0] + 40, rect[1] - 22, rect[0] + 40 + lw, rect[1] + 22),
            label,
            T.TINY,
            p["primary"] if focused else p["text2"],
        )
    shown = "*" * len(v.text) if v.password else v.text
    inner = (rect[0] + 36, rect[1] + 8, rect[2] - 36, rect[3] - 8)
    if shown:
        pt.text(inner, shown, T.BODY, p["text"], valign="top" if v.style.get("multiline") else "center")
    elif not focused:
        pt.text(inner, v.hint, T.BODY, p["text2"])
    if focused:
        last = shown.split("\n")[-1] if shown else ""
        cx = inner[0] + min(
            int(T.font(T.BODY).getlength(_fit(last, T.BODY, inner[2] - inner[0]))) + 4,
            inner[2] - inner[0],
        )
        cy = (inner[1] + inner[3]) // 2 if not v.style.get("multiline") else inner[1] + 34
        d.line([(cx, cy - 28), (cx, cy + 28)], fill=p["primary"], width=4)


def _button(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    variant = v.style.get("variant", "filled")
    if variant == "filled":
        d.rounded_rectangle(
            rect, radius=(rect[3] - rect[1]) // 2, fill=p["primary"] if v.enabled else p["off"]
        )
        pt.text(rect, v.text, T.BODY, p["on_primary"], align="center", bold=True)
    elif variant == "outlined":
        d.rounded_rectangle(rect, radius=(rect[3] - rect[1]) // 2, outline=p["primary"], width=4)
        pt.text(rect, v.text, T.BODY, p["primary"], align="center", bold=True)
    else:
        pt.text(rect, v.text, T.SMALL, p["primary"], align="center", bold=True)


def _tab(pt: _Painter, v: View, rect: Rect) -> None:
    p = pt.pal
    pt.text(
        rect, v.text, T.SMALL, p["primary"] if v.selected else p["text2"], align="center", bold=v.selected
    )
    if v.selected:
        pt.d.rectangle([rect[0] + 40, rect[3] - 10, rect[2] - 40, rect[3]], fill=p["primary"])


def _chip(pt: _Painter, v: View, rect: Rect) -> None:
    p = pt.pal
    fill = p["primary"] if v.checked else p["bg"]
    pt.d.rounded_rectangle(rect, radius=(rect[3] - rect[1]) // 2, fill=fill, outline=p["text2"], width=3)
    pt.text(rect, v.text, T.SMALL, p["on_primary"] if v.checked else p["text"], align="center")


def _picker(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    d.line([(rect[0] + 40, rect[1] + 140), (rect[2] - 40, rect[1] + 140)], fill=p["primary"], width=3)
    d.line([(rect[0] + 40, rect[1] + 280), (rect[2] - 40, rect[1] + 280)], fill=p["primary"], width=3)


def _picker_item(pt: _Painter, v: View, rect: Rect) -> None:
    p = pt.pal
    pt.text(
        rect,
        v.text,
        T.TITLE + 8 if v.selected else T.BODY,
        p["text"] if v.selected else p["text2"],
        align="center",
        bold=v.selected,
    )


def _fab(pt: _Painter, v: View, rect: Rect) -> None:
    pt.d.rounded_rectangle(rect, radius=44, fill=pt.pal["primary"])
    pt.icon(rect, v.style.get("icon", "plus"), pt.pal["on_primary"])


def _scrim(pt: _Painter, v: View, rect: Rect) -> None:
    # Dims everything drawn so far; later views draw on the dimmed image.
    pt.img.paste(Image.eval(pt.img, lambda c: int(c * 0.45)))
    pt.d = ImageDraw.Draw(pt.img)


def _dialog(pt: _Painter, v: View, rect: Rect) -> None:
    pt.d.rounded_rectangle(rect, radius=36, fill=pt.pal["card"])


def _menu(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    d.rounded_rectangle([rect[0] + 6, rect[1] + 8, rect[2] + 6, rect[3] + 8], radius=16, fill=p["divider"])
    d.rounded_rectangle(rect, radius=16, fill=p["card"])


def _menuitem(pt: _Painter, v: View, rect: Rect, pad: int = 56) -> None:
    pt.text((rect[0] + pad, rect[1], rect[2] - 40, rect[3]), v.text, T.BODY, pt.pal["text"])


def _radio(pt: _Painter, v: View, rect: Rect) -> None:
    p = pt.pal
    pad = 56
    cy = (rect[1] + rect[3]) // 2
    cx = rect[0] + pad + 24
    pt.d.ellipse(
        [cx - 24, cy - 24, cx + 24, cy + 24], outline=p["primary"] if v.checked else p["text2"], width=5
    )
    if v.checked:
        pt.d.ellipse([cx - 12, cy - 12, cx + 12, cy + 12], fill=p["primary"])
    _menuitem(pt, v, rect, pad + 80)


def _appicon(pt: _Painter, v: View, rect: Rect) -> None:
    cx = (rect[0] + rect[2]) // 2
    color = v.style.get("color", T.PRIMARY)
    pt.d.rounded_rectangle([cx - 80, rect[1] + 20, cx + 80, rect[1] + 180], radius=48, fill=color)
    pt.text(
        (cx - 80, rect[1] + 20, cx + 80, rect[1] + 180),
        v.text[:1],
        T.TITLE + 20,
        (255, 255, 255),
        align="center",
        bold=True,
    )
    pt.text((rect[0], rect[1] + 190, rect[2], rect[3]), v.text, T.TINY, pt.pal["text"], align="center")


def _keyboard(pt: _Painter, v: View, rect: Rect) -> None:
    pt.keyboard(rect)


def _card(pt: _Painter, v: View, rect: Rect) -> None:
    pt.d.rounded_rectangle(rect, radius=28, fill=pt.pal["surface"])


def _cell(pt: _Painter, v: View, rect: Rect) -> None:
    p, d = pt.pal, pt.d
    if v.selected:
        cx, cy = (rect[0] + rect[2]) // 2, (rect[1] + rect[3]) // 2
        d.ellipse([cx - 52, cy - 52, cx + 52, cy + 52], fill=p["primary"])
    pt.text(rect, v.text, T.SMALL, p["on_primary"] if v.selected else p["text"], align="center")
    if v.style.get("dot"):
        cx = (rect[0] + rect[2]) // 2
        d.ellipse([cx - 8, rect[3] - 26, cx + 8, rect[3] - 10], fill=p["primary"])


_DRAW: dict[ViewKind, Callable[[_Painter, View, Rect], None]] = {
    "appbar": _appbar,
    "row": _row,
    "divider": _divider,
    "text": _text,
    "icon": _icon,
    "switch": _switch,
    "checkbox": _checkbox,
    "field": _field,
    "button": _button,
    "tab": _tab,
    "chip": _chip,
    "picker": _picker,
    "picker_item": _picker_item,
    "fab": _fab,
    "scrim": _scrim,
    "dialog": _dialog,
    "menu": _menu,
    "menuitem": _menuitem,
    "radio": _radio,
    "appicon": _appicon,
    "keyboard": _keyboard,
    "card": _card,
    "cell": _cell,
}
# Kinds that draw their own children (into a clipped sub-image).
_CONTAINERS: dict[ViewKind, Callable[[_Painter, View, int, int], None]] = {"scroll": _scroll}


def status_bar(painter: _Painter, now: datetime, wifi: bool, battery: int) -> None:
    p = painter.pal
    d = painter.d
    d.rectangle([0, 0, T.WIDTH, T.STATUS_H], fill=p["status"])
    painter.text(
        (T.MARGIN, 0, 400, T.STATUS_H), f"{now.hour}:{now.minute:02d}", T.SMALL, p["text"], bold=True
    )
    x = T.WIDTH - T.MARGIN
    d.rounded_rectangle([x - 64, 30, x - 4, 66], radius=6, outline=p["text"], width=4)
    d.rectangle([x - 60, 34, x - 60 + int(52 * battery / 100), 62], fill=p["text"])
    x -= 96
    for i in range(4):
        h = 10 + i * 9
        d.rectangle([x - 60 + i * 14, 66 - h, x - 50 + i * 14, 66], fill=p["text"])
    if wifi:
        painter.icon((x - 190, 8, x - 80, 98), "wifi", p["text"])


# Encoded frames kept per process, by what they show (``content_key``): a revisited screen (the
# strategies replaying one task, a walk back to a list, the stability wait's re-reads) is neither
# drawn nor encoded again. ~200 KB a frame. OFF (0) by default: in the whole test suite's process one
# blob came to stand for 4 observations where a fresh process gives 1 — a sign that the key misses
# something the painter reads — and a wrong screenshot is worse than a slow one. Until the key is
# proven complete, set it > 0 only in benchmarks.
CACHE_FRAMES = 0
_cache: OrderedDict[bytes, bytes] = OrderedDict()
_cache_lock = threading.Lock()


def content_key(frame: Frame, now: datetime, wifi: bool, battery: int) -> bytes:
    """A digest of everything the painter reads: per view (walked in drawing order) its kind,
    rectangles, texts, state flags, style and child count, the theme, and the status bar's minute,
    wifi and battery. Two frames with the same key draw the same pixels."""
    parts = [f"{int(frame.dark)}|{now.hour}:{now.minute:02d}|{int(wifi)}|{battery}"]
    for layer in frame.layers:
        _key_view(layer.root, parts)
    return hashlib.sha1("\x1e".join(parts).encode()).digest()


def _key_view(v: View, out: list[str]) -> None:
    # Style keys are unique strings, so sorting never compares values; a value whose repr is not
    # stable (an object's address) only costs a cache miss.
    out.append(
        repr(
            (
                v.kind,
                v.rect,
                v.full,
                v.text,
                v.desc,
                v.hint,
                v.checked,
                v.focused,
                v.selected,
                v.enabled,
                v.password,
                sorted(v.style.items()),
                len(v.children),
            )
        )
    )
    for child in v.children:
        _key_view(child, out)


def draw(frame: Frame, now: datetime, *, wifi: bool = True, battery: int = 84) -> Image.Image:
    """The frame's pixels (no cache, no encoding)."""
    pal = DARK if frame.dark else LIGHT
    img = Image.new("RGB", (T.WIDTH, T.HEIGHT), pal["bg"])
    painter = _Painter(img, pal)
    for layer in frame.layers:
        painter.view(layer.root)
    status_bar(painter, now, wifi, battery)
    d = painter.d
    d.rounded_rectangle(
        [T.WIDTH // 2 - 110, T.HEIGHT - 44, T.WIDTH // 2 + 110, T.HEIGHT - 32], radius=6, fill=pal["text2"]
    )
    return painter.img


def render_png(frame: Frame, now: datetime, *, wifi: bool = True, battery: int = 84) -> bytes:
    """The frame as PNG bytes: from the cache when a frame showing the same was encoded before."""
    if CACHE_FRAMES <= 0:
        return encode_png(draw(frame, now, wifi=wifi, battery=battery))
    key = content_key(frame, now, wifi, battery)
    with _cache_lock:
        png = _cache.get(key)
        if png is not None:
            _cache.move_to_end(key)
            return png
    png = encode_png(draw(frame, now, wifi=wifi, battery=battery))
    with _cache_lock:
        _cache[key] = png
        while len(_cache) > CACHE_FRAMES:
            _cache.popitem(last=False)
    return png


def clear_cache() -> None:
    """Forget every encoded frame (benchmarks measuring a cold render)."""
    with _cache_lock:
        _cache.clear()


def encode_png(img: Image.Image) -> bytes:
    """An RGB image as a lossless PNG: every row unfiltered, one zlib stream at level 3.

    Pillow's encoder tries five filters on every row before deflating, which costs as much as the
    deflate itself; the simulator's flat screens compress as well without filters (smaller at the
    same level, in fact), so this writes the PNG directly, about twice as fast."""
    if img.mode != "RGB":
        img = img.convert("RGB")
    width, height = img.size
    rows = np.zeros((height, width * 3 + 1), dtype=np.uint8)  # column 0: filter type 0 (None)
    rows[:, 1:] = np.frombuffer(img.tobytes(), dtype=np.uint8).reshape(height, width * 3)
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8-bit RGB, no interlace
    return b"".join(
        (
            b"\x89PNG\r\n\x1a\n",
            _chunk(b"IHDR", header),
            _chunk(b"IDAT", zlib.compress(rows, 3)),
            _chunk(b"IEND", b""),
        )
    )


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


@functools.cache
def blank_png() -> bytes:
    return encode_png(Image.new("RGB", (T.WIDTH, T.HEIGHT), (0, 0, 0)))
