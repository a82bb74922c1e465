"""SMS Messenger (``com.simplemobiletools.smsmessenger``): conversations, compose, reply, archive, block.

``state`` holds the records and queries, ``seed`` the initial data, ``widgets`` the rows, bubbles and
compose bar, ``screens_*`` one function per screen, ``checks`` the checkers.
"""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.sms import screens_compose, screens_menus, screens_settings, screens_threads
from openmobile_core.sim.apps.sms.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.sms.seed import seed_state
from openmobile_core.sim.apps.sms.state import SmsState
from openmobile_core.sim.vocab import CheckerSpec, EntityKind


class SmsApp(App):
    package = "com.simplemobiletools.smsmessenger"
    key = "sms"
    label = "Messages"
    launch_screen = "main"
    main_activity = ".activities.MainActivity"
    icon_color = (0, 137, 123)

    def initial_state(self, rng: random.Random, now: datetime) -> SmsState:
        return seed_state(rng, now)

    def register(self) -> None:
        for screen in (
            screens_threads.main,
            screens_menus.main_more,
            screens_threads.thread,
            screens_menus.thread_more,
            screens_menus.thread_menu,
            screens_menus.message_menu,
            screens_menus.delete_dialog,
            screens_compose.new_conversation,
            screens_compose.search,
            screens_threads.details,
            screens_threads.archived,
            screens_settings.settings,
            screens_settings.font_size,
            screens_settings.theme,
            screens_settings.blocked,
        ):
            screen(self)

    def vocabulary(self) -> tuple[CheckerSpec, ...]:
        return CHECKERS

    def entity_kinds(self) -> tuple[EntityKind, ...]:
        return ENTITIES
