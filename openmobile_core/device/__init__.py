"""Devices: the Device protocol, the simulated phone's device, the uiautomator2 driver and the pool."""
