"""The simulated phone's face to adb clients: a fake adb server, its shell, sync and uiautomator RPC."""
