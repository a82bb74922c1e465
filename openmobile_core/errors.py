"""Typed error hierarchy; every error says whether retrying the same work may succeed."""

from __future__ import annotations


class OpenMobileError(Exception):
    """Base of every error the factory raises on purpose.

    ``transient`` drives retries: a transient error (a lost device, a rate limit, a timeout)
    may succeed on retry; a permanent one (bad config, malformed input) will not.
    """

    transient: bool = False

    def __init__(self, message: str, *, transient: bool | None = None) -> None:
        super().__init__(message)
        if transient is not None:
            self.transient = transient

    @property
    def message(self) -> str:
        return str(self)


class ConfigError(OpenMobileError):
    """Invalid configuration: a bad file, key or value."""


class StoreError(OpenMobileError):
    """The store cannot do what was asked (schema mismatch, constraint, locked file)."""


class BlobCorruptError(StoreError):
    """A blob's bytes do not match the content hash in its name."""


class BlobNotFoundError(StoreError):
    """A blob referenced by a row is missing from the blob folder."""


class BlobWriteError(StoreError):
    """A blob could not be written (disk full, read-only or gone); nothing of it was left behind.

    Permanent: retrying on the same full disk does not help. Free space, then ``openmobile rerun
    --failed`` redoes the shard."""


class HierarchyParseError(OpenMobileError):
    """An accessibility hierarchy dump could not be parsed."""


class HierarchyTooLargeError(HierarchyParseError):
    """A hierarchy dump is larger than ``devices.max_hierarchy_bytes``: refused unparsed, never retried."""


class ActionError(OpenMobileError):
    """An action is invalid (unknown type, missing or out-of-range argument) or cannot be parsed."""


class DeviceError(OpenMobileError):
    """A device operation failed."""


class DeviceDisconnectedError(DeviceError):
    """The device went away (adb lost, server killed, emulator crashed); retry on another lease."""

    transient = True


class DeviceTimeoutError(DeviceError):
    """A device call did not answer within its timeout."""

    transient = True


class ScreenNotStableError(DeviceError):
    """The screen kept changing past the stability bound."""

    transient = True


class BlankScreenshotError(DeviceError):
    """The device kept returning a blank (one-colour) screenshot: a capture of no frame."""

    transient = True


class SystemDialogError(DeviceError):
    """A system dialog about the app came up (it crashed or hung): a fault of the device run, not a
    screen of the app; the session or episode is replayed from its start."""

    transient = True


class AppCrashedError(SystemDialogError):
    """The app crashed: the system's 'keeps stopping' dialog is on screen."""


class AppNotRespondingError(SystemDialogError):
    """The app stopped responding: the system's ANR ('isn't responding') dialog is on screen."""


class NoDeviceAvailableError(DeviceError):
    """The pool has no healthy device to lease."""

    transient = True


class ModelError(OpenMobileError):
    """A model call failed after its retries."""


class ModelOutputError(ModelError):
    """A model reply never validated against its schema."""


class ModelRequestError(ModelError):
    """A model request failed: after its retries (transient causes) or at once (a 4xx other than 429)."""

    def __init__(
        self,
        message: str,
        *,
        transient: bool | None = None,
        status_code: int | None = None,
        attempts: int = 0,
    ) -> None:
        super().__init__(message, transient=transient)
        self.status_code = status_code
        self.attempts = attempts


class ModelRateLimitError(ModelRequestError):
    """The provider kept answering 429 (rate limit or quota) through every retry."""

    transient = True


class ModelTimeoutError(ModelRequestError):
    """The model did not answer within its timeout through every retry."""

    transient = True


class ModelServerError(ModelRequestError):
    """5xx answers or connection failures through every retry."""

    transient = True


class ModelClientError(ModelRequestError):
    """The provider rejected the request itself (bad request, auth, unknown model): retrying won't help."""

    transient = False


class ImageDecodeError(OpenMobileError):
    """Bytes given as a screenshot are not a readable image."""


class ExportError(OpenMobileError):
    """An export or import cannot be made as asked (an existing output, a malformed input folder)."""


def is_transient(exc: BaseException) -> bool:
    """Whether ``exc`` is worth retrying; unknown exceptions are not."""
    return bool(getattr(exc, "transient", False))
