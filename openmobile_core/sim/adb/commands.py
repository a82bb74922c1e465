"""The shell commands of a simulated device, one handler each: ``(device, argv[1:], stdin) → (output, exit)``.

What adbutils and uiautomator2 run (``wm size``, ``dumpsys window windows``, ``monkey``, ``am``, ``pm``,
``ime``, ``ps``, ``getprop``, ``screencap -p``, ``toybox md5sum``, ``input``, ``uiautomator dump``)
and the file commands that app-data resets use (``cp -a``, ``rm -rf``, ``mkdir -p``, ``test -d``).
"""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.adb.android import LATIN_IME, SimAndroid
from openmobile_core.sim.phone import LAUNCHER, SYSTEM

KEYCODES = {"3": "home", "4": "back", "66": "enter", "82": "menu"}
KEYNAMES = {"HOME": "home", "BACK": "back", "ENTER": "enter", "MENU": "menu"}
Result = tuple[bytes, int]
Handler = Callable[[SimAndroid, list[str], bytes], Result]


def _ok(text: str = "", code: int = 0) -> Result:
    return text.encode(), code


def fail(text: str, code: int = 1) -> Result:
    return (text + "\n").encode() if text else b"", code


def _echo(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    return _ok(" ".join(a for a in args if a != "-n") + ("" if "-n" in args else "\n"))


def _wm(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    w, h = dev.size
    if args[:1] == ["size"]:
        return _ok(f"Physical size: {w}x{h}\n")
    if args[:1] == ["density"]:
        return _ok("Physical density: 420\n")
    return _ok()


def _dumpsys(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    package, activity = dev.foreground()
    w, h = dev.size
    what = args[0] if args else ""
    if what == "window":
        return _ok(
            "WINDOW MANAGER WINDOWS (dumpsys window windows)\n"
            f"  Window #0 Window{{5a1c0de u0 {package}/{activity}}}:\n"
            f"  mCurrentFocus=Window{{5a1c0de u0 {package}/{activity}}}\n"
            f"  mFocusedApp=ActivityRecord{{7f3e21 u0 {package}/{activity} t12}}\n"
        )
    if what == "activity":
        pid = dev.pid_of(package)
        return _ok(
            f"  mResumedActivity: ActivityRecord{{7f3e21 u0 {package}/{activity} t12}}\n"
            f"  ACTIVITY {package}/{activity} 7f3e21 pid={pid}\n"
        )
    if what == "display":
        return _ok(
            f"  mViewports=[DisplayViewport{{type=INTERNAL, valid=true, isActive=true, displayId=0, "
            f"physicalPort=0, orientation=0, logicalFrame=Rect(0, 0 - {w}, {h}), "
            f"deviceWidth={w}, deviceHeight={h}}}]\n"
            f"  mBaseDisplayInfo=DisplayInfo{{real {w} x {h}, rotation 0, density 420}}\n"
        )
    if what == "power":
        return _ok("  mWakefulness=Awake\n  Display Power: state=ON\n  mHoldingDisplaySuspendBlocker=true\n")
    if what == "input_method":
        return _ok(f"  mCurMethodId={LATIN_IME}\n  mInputShown={str(dev.phone.frame().keyboard).lower()}\n")
    if what == "package":
        return _ok("  versionCode=1 minSdk=29 targetSdk=34\n  versionName=1.0\n" if args[1:] else "")
    return _ok()


def _launch(dev: SimAndroid, package: str) -> bool:
    if package not in dev.phone.apps or package == SYSTEM:
        return False
    dev.phone.launch(package)
    return True


def _monkey(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    package = args[args.index("-p") + 1] if "-p" in args[:-1] else ""
    if not _launch(dev, package):
        return fail("** No activities found to run, monkey aborted.", 251)
    return _ok(
        "  bash arg: -p\n  bash arg: "
        + package
        + "\nEvents injected: 1\n## Network stats: elapsed time=12ms\n"
    )


def _am(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    sub = args[0] if args else ""
    if sub in ("start", "start-activity"):
        if "-n" not in args[:-1]:
            return fail("Error: Activity not started, unable to resolve Intent", 1)
        component = args[args.index("-n") + 1]
        if not _launch(dev, component.split("/", 1)[0]):
            return fail(f"Error: Activity class {{{component}}} does not exist.", 1)
        return _ok(f"Starting: Intent {{ cmp={component} }}\n")
    if sub in ("force-stop", "kill") and len(args) > 1:
        if args[-1] in dev.phone.apps and args[-1] not in (LAUNCHER, SYSTEM):
            dev.phone.stop(args[-1])
        return _ok()
    if sub == "broadcast":
        action = args[args.index("-a") + 1] if "-a" in args[:-1] else ""
        return _ok(f"Broadcasting: Intent {{ act={action} flg=0x400000 }}\nBroadcast completed: result=0\n")
    return _ok()


def _pm(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    sub = args[0] if args else ""
    if sub == "list" and args[1:2] == ["packages"]:
        flags = [a for a in args[2:] if a.startswith("-")]
        name_filter = next((a for a in args[2:] if not a.startswith("-")), "")
        packages = sorted(dev.phone.apps)
        if "-3" in flags:
            packages = [p for p in packages if p not in (LAUNCHER, SYSTEM, "com.android.settings")]
        return _ok("".join(f"package:{p}\n" for p in packages if name_filter in p))
    if sub == "clear" and len(args) > 1:
        package = args[-1]
        if package not in dev.phone.apps:
            return fail("Failed", 1)
        dev.phone.reset_app(package, 0)
        return _ok("Success\n")
    if sub == "path" and len(args) > 1:
        if args[-1] not in dev.phone.apps:
            return b"", 1
        return _ok(f"package:/data/app/~~sim/{args[-1]}/base.apk\n")
    if sub == "grant":
        return _ok()
    if sub.startswith("install"):  # say so, rather than report an install that did not happen
        return fail(
            "Failure [INSTALL_FAILED_INTERNAL_ERROR: the simulated device cannot install packages]", 1
        )
    return _ok()


def _ime(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    if args[:1] == ["list"]:
        return _ok(LATIN_IME + "\n")
    if args[:1] in (["enable"], ["set"]) and args[1:] and args[1] != LATIN_IME:
        return fail(f"Unknown input method {args[1]} cannot be enabled for user #0", 255)
    return _ok()


def _settings(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    if args[:1] == ["get"] and args[-1:] == ["default_input_method"]:
        return _ok(LATIN_IME + "\n")
    if args[:1] == ["get"]:
        return _ok("null\n")
    return _ok()


def _ps(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    lines = ["USER           PID  PPID     VSZ    RSS WCHAN            ADDR S NAME"]
    for package in dev.running_packages():
        pid = dev.pid_of(package)
        lines.append(f"u0_a{pid % 1000:<8} {pid:>5}   312 1010000  27580 SyS_epoll_ 0000000000 S {package}")
    if dev.uiautomator_running:
        lines.append("shell          9020  9012 1010000  61000 SyS_epoll_ 0000000000 S app_process")
    return _ok("\n".join(lines) + "\n")


def _pidof(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    pids = [str(dev.pid_of(a)) for a in args if a in dev.running_packages()]
    return _ok(" ".join(pids) + "\n") if pids else (b"", 1)


def _getprop(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    if args:
        return _ok(dev.props.get(args[0], "") + "\n")
    return _ok("".join(f"[{k}]: [{v}]\n" for k, v in sorted(dev.props.items())))


def _screencap(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    png = dev.phone.screenshot()
    files = [a for a in args if not a.startswith("-") and a.startswith("/")]
    if files:
        dev.write(files[0], png)
        return b"", 0
    return png, 0


def _md5sum(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    out, status = [], 0
    for path in [a for a in args if not a.startswith("-")]:
        entry = dev.files.get(dev.norm(path))
        if entry is None:
            out.append(f"md5sum: {path}: No such file or directory")
            status = 1
        else:
            out.append(f"{entry.md5}  {path}")
    return _ok("\n".join(out) + "\n", status)


def _toybox(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    if not args:
        return _ok("toybox 0.8.9-android\n")
    handler = COMMANDS.get(args[0])
    if handler is None:
        return fail(f"toybox: Unknown command {args[0]}", 1)
    return handler(dev, args[1:], stdin)


def _input(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    words = [a for a in args if a not in ("touchscreen", "keyboard") and not a.startswith("-d")]
    sub, rest = (words[0], words[1:]) if words else ("", [])
    nums = [int(float(v)) for v in rest if v.lstrip("-").replace(".", "", 1).isdigit()]
    if sub == "tap" and len(nums) >= 2:
        dev.phone.tap(nums[0], nums[1])
    elif sub in ("swipe", "draganddrop") and len(nums) >= 4:
        if abs(nums[0] - nums[2]) < 10 and abs(nums[1] - nums[3]) < 10 and len(nums) > 4 and nums[4] >= 400:
            dev.phone.long_press(nums[0], nums[1])
        else:
            dev.phone.swipe(*nums[:4])
    elif sub == "keyevent":
        for key in [r for r in rest if not r.startswith("--")]:
            name = KEYCODES.get(key) or KEYNAMES.get(key.upper().removeprefix("KEYCODE_"))
            if name is not None:
                dev.phone.press_key(name)
    elif sub == "text" and rest:
        dev.phone.type_text(" ".join(rest).replace("%s", " "))
    else:
        return fail("Usage: input [<source>] <command> [<arg>...]", 1)
    return _ok()


def _uiautomator(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    if args[:1] == ["dump"]:
        path = next((a for a in args[1:] if a.startswith("/")), "/sdcard/window_dump.xml")
        dev.write(path, dev.phone.hierarchy().encode())
        return _ok(f"UI hierchary dumped to: {path}\n")
    return fail("Usage: uiautomator <subcommand> [options]", 1)


def _rm(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    force = any(a.startswith("-") and "f" in a for a in args)
    status, out = 0, []
    for path in [a for a in args if not a.startswith("-")]:
        if not dev.remove(path) and not force:
            out.append(f"rm: {path}: No such file or directory")
            status = 1
    return _ok("".join(o + "\n" for o in out), status)


def _mkdir(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    for path in [a for a in args if not a.startswith("-")]:
        dev.mkdir(path)
    return _ok()


def _cp(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    paths = [a for a in args if not a.startswith("-")]
    if len(paths) != 2:
        return fail("cp: Needs 2 arguments", 1)
    src, dst = paths[0].removesuffix("/."), paths[1].rstrip("/") or "/"
    if not dev.copy(src, dst):
        return fail(f"cp: {src}: No such file or directory", 1)
    return _ok()


def _test(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    args = [a for a in args if a not in ("[", "]")]
    if len(args) == 2 and args[0] in ("-d", "-e", "-f"):
        mode = dev.stat(args[1])[0]
        ok = {"-e": mode != 0, "-d": mode & 0o040000 != 0, "-f": mode & 0o100000 != 0}[args[0]]
        return b"", 0 if ok else 1
    return b"", 1


def _cat(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    if not args:
        return stdin, 0
    data = dev.read(args[0])
    if data is None:
        return fail(f"cat: {args[0]}: No such file or directory", 1)
    return data, 0


def _ls(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    path = next((a for a in args if not a.startswith("-")), "/")
    if not dev.exists(path):
        return fail(f"ls: {path}: No such file or directory", 1)
    names = dev.listdir(path) if dev.stat(path)[0] & 0o040000 else [path]
    return _ok("".join(n + "\n" for n in names))


def _grep(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    pattern = next((a for a in args if not a.startswith("-")), "")
    lines = [ln for ln in stdin.decode(errors="replace").splitlines() if pattern in ln]
    return _ok("".join(ln + "\n" for ln in lines), 0 if lines else 1)


def _true(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    return b"", 0


def _false(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    return b"", 1


def _id(dev: SimAndroid, args: list[str], stdin: bytes) -> Result:
    return _ok("uid=0(root) gid=0(root) groups=0(root) context=u:r:su:s0\n")


COMMANDS: dict[str, Handler] = {
    "echo": _echo,
    "wm": _wm,
    "dumpsys": _dumpsys,
    "monkey": _monkey,
    "am": _am,
    "pm": _pm,
    "ime": _ime,
    "settings": _settings,
    "ps": _ps,
    "pidof": _pidof,
    "getprop": _getprop,
    "setprop": _true,
    "screencap": _screencap,
    "md5sum": _md5sum,
    "md5": _md5sum,
    "toybox": _toybox,
    "input": _input,
    "uiautomator": _uiautomator,
    "rm": _rm,
    "mkdir": _mkdir,
    "cp": _cp,
    "test": _test,
    "[": _test,
    "cat": _cat,
    "ls": _ls,
    "grep": _grep,
    "restorecon": _true,
    "chmod": _true,
    "chown": _true,
    "sync": _true,
    "sleep": _true,
    "true": _true,
    "false": _false,
    "id": _id,
    "whoami": lambda dev, args, stdin: _ok("root\n"),
}
