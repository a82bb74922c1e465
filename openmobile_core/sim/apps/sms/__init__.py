"""SMS Messenger (``com.simplemobiletools.smsmessenger``): conversations, compose, reply, archive, block.

``state`` holds the records and queries, ``seed`` the initial data, ``widgets`` the rows, bubbles and
compose bar, ``screens_*`` one function per screen, ``checks`` the checkers.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.sms import screens_compose, screens_menus, screens_settings, screens_threads
from openmobile_core.sim.apps.sms.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.sms.seed import seed_state


class SmsApp(App):
    SCREENS = (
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
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
