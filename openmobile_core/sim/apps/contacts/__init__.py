"""Contacts (``com.google.android.contacts``): the contact list with letter headers, favorites,
search, contact details with call/text/email, delete and share, the edit form, labels and settings.

``state`` holds the records and queries, ``seed`` the initial data, ``widgets`` the shared rows,
``screens_*`` one function per screen, ``checks`` the checkers.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.contacts import screens_browse, screens_forms
from openmobile_core.sim.apps.contacts.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.contacts.seed import seed_state
from openmobile_core.sim.apps.contacts.state import Contact, ContactsState

__all__ = ["Contact", "ContactsApp", "ContactsState"]


class ContactsApp(App):
    SCREENS = (
        screens_browse.main,
        screens_browse.main_menu,
        screens_browse.search,
        screens_browse.detail,
        screens_browse.detail_menu,
        screens_browse.delete_confirm,
        screens_browse.share,
        screens_forms.edit,
        screens_forms.labels,
        screens_forms.label_choice,
        screens_forms.label_create,
        screens_forms.settings,
        screens_forms.sort_by,
        screens_forms.name_format,
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
