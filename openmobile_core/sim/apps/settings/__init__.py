"""Settings (``com.android.settings``): network, Wi-Fi, hotspot, Bluetooth, display, battery, sound, about.

``state`` holds the records and queries, ``seed`` the initial data, ``screens_*`` one function per
screen, ``checks`` the checkers.
"""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.settings import screens_connections, screens_device, screens_main
from openmobile_core.sim.apps.settings.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.settings.seed import seed_state
from openmobile_core.sim.apps.settings.state import Network, SettingsState
from openmobile_core.sim.vocab import CheckerSpec, EntityKind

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
            screens_connections.network,
            screens_connections.wifi,
            screens_connections.wifi_connect,
            screens_connections.network_detail,
            screens_connections.add_network,
            screens_connections.hotspot,
            screens_connections.hotspot_name,
            screens_connections.bluetooth,
            screens_connections.bt_device,
            screens_connections.bt_pair,
            screens_device.display,
            screens_device.brightness,
            screens_device.font_size,
            screens_device.screen_timeout,
            screens_device.battery,
            screens_device.sound,
            screens_device.volume,
            screens_device.about,
            screens_device.device_name,
        ):
            screen(self)

    def vocabulary(self) -> tuple[CheckerSpec, ...]:
        return CHECKERS

    def entity_kinds(self) -> tuple[EntityKind, ...]:
        return ENTITIES
