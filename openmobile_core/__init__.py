"""OpenMobile Factory core library: devices, simulator, UI types, stages and the store (no Prefect here)."""

__version__ = "0.1.0"
