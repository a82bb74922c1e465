"""Settings' initial data drawn from the seed: nearby networks, Bluetooth devices, display choices."""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.apps.settings.state import TIMEOUTS, Network, SettingsState

SSIDS = [
    "HomeNet",
    "Starbucks WiFi",
    "Office-5G",
    "NETGEAR42",
    "Linksys_Guest",
    "TP-Link_8C1A",
    "CoffeeHouse",
    "Library Public",
    "xfinitywifi",
    "AndroidAP",
    "Pixel Hotspot",
    "GuestNetwork",
]
BT_DEVICES = [
    "Pixel Buds Pro",
    "JBL Flip 5",
    "Car Audio",
    "Galaxy Watch",
    "Bose QC45",
    "Logitech K380",
    "Sony WH-1000XM4",
    "Fitbit Charge 5",
    "Echo Dot",
    "MX Master 3",
]


def seed_state(rng: random.Random, now: datetime) -> SettingsState:
    ssids = rng.sample(SSIDS, rng.randint(5, 9))
    networks = [Network(s, rng.random() < 0.8, rng.randint(1, 4)) for s in ssids]
    networks[0].saved = True
    networks[0].password = "".join(rng.choice("abcdefgh12345678") for _ in range(10))
    devices = rng.sample(BT_DEVICES, 6)
    return SettingsState(
        wifi=rng.random() < 0.8,
        networks=networks,
        connected=networks[0].ssid,
        bluetooth=rng.random() < 0.5,
        paired=devices[:2],
        available_bt=devices[2:],
        brightness=rng.choice([30, 40, 50, 60, 70, 80]),
        dark_theme=rng.random() < 0.2,
        font_size=rng.choice(["Default", "Default", "Large"]),
        screen_timeout=rng.choice(TIMEOUTS[1:4]),
        battery_percentage=rng.random() < 0.5,
        device_name=rng.choice(["Pixel 7", "My Pixel", "Alex's phone", "Pixel"]),
    )
