"""Settings (``com.android.settings``): network, Wi-Fi, hotspot, Bluetooth, display, battery, sound, about.

``state`` holds the records and queries, ``seed`` the initial data, ``screens_*`` one function per
screen, ``checks`` the checkers.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.settings import screens_connections, screens_device, screens_main
from openmobile_core.sim.apps.settings.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.settings.seed import seed_state
from openmobile_core.sim.apps.settings.state import Network, SettingsState

__all__ = ["Network", "SettingsApp", "SettingsState"]


class SettingsApp(App):
    SCREENS = (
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
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
