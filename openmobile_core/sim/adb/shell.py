"""The simulated device's ``adb shell``: a small interpreter for what adbutils and uiautomator2 send.

Supports ``;``, ``&&``, ``||`` and ``|`` lists, ``$?`` (uiautomator2 appends ``; echo X4EXIT:$?``
to read exit codes), ``>`` and ``<`` redirection to and from the fake file system and
``NAME=value`` prefixes; the commands themselves are in ``commands``.
"""

from __future__ import annotations

import shlex

from openmobile_core.sim.adb.android import UIAUTOMATOR_PORT, SimAndroid
from openmobile_core.sim.adb.commands import COMMANDS, Result, fail

UIAUTOMATOR_MAIN = "com.wetest.uia2.Main"


def uiautomator_launch_port(command: str) -> int | None:
    """The port of ``CLASSPATH=… app_process / com.wetest.uia2.Main -p PORT``, else ``None``."""
    if UIAUTOMATOR_MAIN not in command or "app_process" not in command:
        return None
    try:
        words = shlex.split(command)
    except ValueError:
        return None
    if "-p" in words[:-1]:
        value = words[words.index("-p") + 1]
        if value.isdigit():
            return int(value)
    return UIAUTOMATOR_PORT


def split_list(command: str) -> list[tuple[str, str]]:
    """``a; b && c | d`` → ``[("", "a"), (";", "b"), ("&&", "c"), ("|", "d")]`` (quotes respected)."""
    parts: list[tuple[str, str]] = []
    op, buf, quote, i = "", [], "", 0
    while i < len(command):
        ch = command[i]
        if quote:
            buf.append(ch)
            if ch == "\\" and quote == '"' and i + 1 < len(command):
                buf.append(command[i + 1])
                i += 1
            elif ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
            buf.append(ch)
        elif ch == "\\" and i + 1 < len(command):
            buf.extend(command[i : i + 2])
            i += 1
        elif command.startswith(("&&", "||"), i):
            parts.append((op, "".join(buf)))
            op, buf = command[i : i + 2], []
            i += 1
        elif ch in ";|\n":
            parts.append((op, "".join(buf)))
            op, buf = (";" if ch == "\n" else ch), []
        else:
            buf.append(ch)
        i += 1
    parts.append((op, "".join(buf)))
    return [(o, s) for o, s in parts if s.strip()]


def run(dev: SimAndroid, command: str) -> Result:
    """Run a shell command line on the simulated device; (stdout+stderr bytes, exit code)."""
    out = bytearray()
    status = 0
    piped = b""
    parts = split_list(command)
    for i, (op, segment) in enumerate(parts):
        stdin, piped = (piped if op == "|" else b""), b""
        if (op == "&&" and status != 0) or (op == "||" and status == 0):
            continue
        try:
            words = [w.replace("$?", str(status)) for w in shlex.split(segment)]
        except ValueError as exc:
            return bytes(out) + f"/system/bin/sh: syntax error: {exc}\n".encode(), 2
        words, target, source = _redirections(words)
        if source is not None and source != "/dev/null":
            with dev.lock:
                data = dev.read(source)
            if data is None:
                out += f"/system/bin/sh: can't open '{source}': No such file or directory\n".encode()
                status = 1
                continue
            stdin = data
        while words and "=" in words[0] and words[0].split("=", 1)[0].isidentifier():
            words = words[1:]  # NAME=value prefixes: the environment of the command
        if not words:
            continue
        handler = COMMANDS.get(words[0].rsplit("/", 1)[-1])
        with dev.lock:
            if handler is None:
                data, status = fail(f"/system/bin/sh: {words[0]}: inaccessible or not found", 127)
            else:
                data, status = handler(dev, words[1:], stdin)
            if target is not None:
                if target != "/dev/null":
                    dev.write(target, data)
                data = b""
        if i + 1 < len(parts) and parts[i + 1][0] == "|":
            piped = data
        else:
            out += data
    return bytes(out), status


def _redirections(words: list[str]) -> tuple[list[str], str | None, str | None]:
    """(the command's words, the file stdout goes to, the file stdin comes from)."""
    kept: list[str] = []
    target: str | None = None
    source: str | None = None
    i = 0
    while i < len(words):
        w = words[i]
        if w == "<" and i + 1 < len(words):
            source = words[i + 1]
            i += 2
            continue
        if w.startswith("<") and len(w) > 1 and not w.startswith("<<"):
            source = w[1:]
            i += 1
            continue
        if w in (">", ">>", "1>") and i + 1 < len(words):
            target = words[i + 1]
            i += 2
            continue
        if w.startswith("2>") or w == "&>":
            i += 2 if w in ("2>", "&>") else 1
            continue
        if w.startswith(">") and len(w) > 1:
            target = w.lstrip(">")
            i += 1
            continue
        kept.append(w)
        i += 1
    return kept, target, source
