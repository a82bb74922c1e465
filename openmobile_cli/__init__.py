"""The ``openmobile`` command line: the entry layer above flows (nothing imports it)."""
