"""Settings (``com.android.settings``): network, Wi-Fi, hotspot, Bluetooth, display, battery, sound, about.

``state`` holds the records and queries, ``seed`` the initial data, ``screens_*`` one function per
screen, ``checks`` the checkers.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.settings import (
    screens_bluetooth,
    screens_device,
    screens_display,
    screens_main,
    screens_network,
)
from openmobile_core.sim.apps.settings.checks import CHECKERS
from openmobile_core.sim.apps.settings.seed import seed_state
from openmobile_core.sim.apps.settings.state import Network, SettingsState

__all__ = ["Network", "SettingsApp", "SettingsState"]


class SettingsApp(App):
    package = "com.android.settings"
    key = "settings"
    label = "Settings"
    launch_screen = "main"
    main_activity = ".Settings"
    icon_color = (95, 99, 104)

    def initial_state(self, rng: random.Random, now: datetime) -> SettingsState:
        return seed_state(rng)

    def register(self) -> None:
        for screen in (
            screens_main.main,
            screens_main.search,
            screens_network.network,
            screens_network.wifi,
            screens_network.wifi_connect,
            screens_network.network_detail,
            screens_network.add_network,
            screens_network.hotspot,
            screens_network.hotspot_name,
            screens_bluetooth.bluetooth,
            screens_bluetooth.bt_device,
            screens_bluetooth.bt_pair,
            screens_display.display,
            screens_display.brightness,
            screens_display.font_size,
            screens_display.screen_timeout,
            screens_device.battery,
            screens_device.sound,
            screens_device.volume,
            screens_device.about,
            screens_device.device_name,
        ):
            screen(self)

    def checkers(self) -> dict[str, Callable[..., bool]]:
        return dict(CHECKERS)
