"""Offline task recipes for Settings: connectivity, display, sound, hotspot and device questions."""

from __future__ import annotations

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, joined, q, recipe
from openmobile_core.sim.apps.settings.state import FONT_SIZES, TIMEOUTS

_DEVICE_NAMES = ["Maya's Pixel", "Travel Phone", "Kitchen Pixel", "Work Phone 2", "Leo's Android"]
_HOTSPOTS = ["TravelSpot", "CampNet", "Road Trip WiFi", "Backpack AP", "Cafe Share"]


@recipe("settings.connect_wifi", "wi-fi", "wifi", "network", "internet", "connect")
def connect_wifi(c: RecipeCtx) -> Draft | None:
    s = c.state
    options = [
        n.ssid for n in s.networks if (n.saved or not n.secured) and not (s.wifi and s.connected == n.ssid)
    ]
    if not options:
        return None
    ssid = c.pick(options)
    return Draft(
        f"Make sure Wi-Fi is on and connect the phone to the {q(ssid)} network.",
        f"{ssid} is in range and needs no new password, so the connection can be made offline.",
        (("wifi_is", (True,)), ("connected_to", (ssid,))),
    )


@recipe("settings.pair_bluetooth", "bluetooth", "pair", "device")
def pair_bluetooth(c: RecipeCtx) -> Draft | None:
    if not c.state.available_bt:
        return None
    name = c.pick(c.state.available_bt)
    return Draft(
        f"Turn on Bluetooth and pair this phone with the {q(name)} device.",
        f"{name} is listed among the available Bluetooth devices.",
        (("bluetooth_is", (True,)), ("paired_with", (name,))),
    )


@recipe("settings.display", "display", "dark", "theme", "font", "text size")
def display(c: RecipeCtx) -> Draft | None:
    size = c.pick([f for f in FONT_SIZES if f != c.state.font_size])
    dark = not c.state.dark_theme
    mode = "dark" if dark else "light"
    return Draft(
        f"Switch the phone to the {mode} theme and change the font size to {q(size)}.",
        "The display page holds both the theme switch and the font size choice.",
        (("dark_theme_is", (dark,)), ("font_size_is", (size,))),
    )


@recipe("settings.power", "battery", "saver", "timeout", "sleep", "screen")
def power(c: RecipeCtx) -> Draft | None:
    timeout = c.pick([t for t in TIMEOUTS[:3] if t != c.state.screen_timeout])
    checks = [("screen_timeout_is", (timeout,))]
    if not c.state.battery_saver:
        checks.append(("battery_saver_is", (True,)))
    return Draft(
        f"To save power, turn on Battery Saver and let the screen go dark after {q(timeout)} of inactivity.",
        "Battery saver and the screen timeout together reduce power use.",
        tuple(checks),
    )


@recipe("settings.rename_device", "about", "device name", "phone name", "rename")
def rename_device(c: RecipeCtx) -> Draft | None:
    name = c.fresh(_DEVICE_NAMES, [c.state.device_name])
    assert name is not None
    return Draft(
        f"Rename this phone to {q(name)} in the About phone section.",
        "The device name is editable in About phone and shows to other devices.",
        (("device_name_is", (name,)),),
    )


@recipe("settings.hotspot", "hotspot", "tethering", "share")
def hotspot(c: RecipeCtx) -> Draft | None:
    name = c.fresh(_HOTSPOTS, [c.state.hotspot_name])
    assert name is not None
    return Draft(
        f"Rename the Wi-Fi hotspot to {q(name)} and switch the hotspot on so my laptop can use it.",
        "The hotspot page lets the user rename and enable the hotspot.",
        (("hotspot_name_is", (name,)), ("hotspot_is", (True,))),
    )


@recipe("settings.quiet", "volume", "sound", "ring", "do not disturb", "vibration")
def quiet(c: RecipeCtx) -> Draft | None:
    level = c.pick([v for v in (1, 2, 3) if v != c.state.ring_volume])
    checks = [("volume_is", ("ring", level))]
    if not c.state.dnd:
        checks.append(("dnd_is", (True,)))
    return Draft(
        f"I'm heading into a meeting: lower the ring volume to {level} and turn on Do Not Disturb.",
        "Sound settings hold the ring volume and Do Not Disturb.",
        tuple(checks),
    )


@recipe("settings.flight", "airplane", "flight", "mobile network")
def flight(c: RecipeCtx) -> Draft | None:
    if c.state.airplane:
        return None
    return Draft(
        "Before my flight, switch on 'Airplane mode' and also enable 'Battery Saver' to stretch the charge.",
        "Airplane mode and battery saver are both in the quick settings pages.",
        (("airplane_is", (True,)), ("battery_saver_is", (True,))),
    )


@recipe("settings.ask_paired", "bluetooth", "paired", "connected devices")
def ask_paired(c: RecipeCtx) -> Draft | None:
    paired = sorted(c.state.paired)
    return Draft(
        "How many Bluetooth devices are listed under 'Paired devices' in Settings? Answer with a single number.",
        "The Bluetooth page lists the paired devices.",
        (),
        str(len(paired)),
    )


@recipe("settings.ask_saved_networks", "wi-fi", "saved", "network")
def ask_saved(c: RecipeCtx) -> Draft | None:
    saved = [n.ssid for n in c.state.networks if n.saved]
    if not saved:
        return None
    return Draft(
        "Which networks on the 'Wi-Fi' page are marked as 'Saved'? Answer with their names only, separated by commas.",
        "Saved networks are listed on the Wi-Fi page.",
        (),
        joined(saved),
    )


RECIPES = (
    connect_wifi,
    pair_bluetooth,
    display,
    power,
    rename_device,
    hotspot,
    quiet,
    flight,
    ask_paired,
    ask_saved,
)
