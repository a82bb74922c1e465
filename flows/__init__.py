"""Prefect flows: control flow only."""

import logging

# The core logs progress at INFO through stdlib loggers; with PREFECT_LOGGING_EXTRA_LOGGERS=openmobile_core
# (the CLI sets it; workers started by `openmobile worker` inherit it) Prefect sends them to the run's
# logs, but a logger without a level of its own would keep only warnings.
logging.getLogger("openmobile_core").setLevel(logging.INFO)
