"""The launcher (``com.google.android.apps.nexuslauncher``): a home screen of app icons and an
all-apps list. It has no data of its own, so no ``state``, ``seed`` or ``checks``."""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.launcher import screens_home


class Launcher(App):
    SCREENS = (
        screens_home.home,
        screens_home.all_apps,
    )
