"""The launcher (``com.google.android.apps.nexuslauncher``): a home screen of app icons and an
all-apps list. It has no data of its own, so no ``state``, ``seed`` or ``checks``."""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.launcher import screens_home


class Launcher(App):
    package = "com.google.android.apps.nexuslauncher"
    key = "launcher"
    label = "Pixel Launcher"
    launch_screen = "home"
    main_activity = "com.android.launcher3.uioverride.QuickstepLauncher"

    def initial_state(self, rng: random.Random, now: datetime) -> None:
        return None

    def register(self) -> None:
        for screen in (screens_home.home, screens_home.all_apps):
            screen(self)
