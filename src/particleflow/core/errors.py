"""Errors a user can act on: they name the field, the bad value and what is allowed."""


class CaseError(ValueError):
    """A case (or override) that cannot be run, found before any work is done.

    ``path`` is the dotted path of the offending field in the case file, e.g.
    ``components.kernel.type``.
    """

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)


class SimulationError(RuntimeError):
    """A run that went bad (non-finite values, particles lost): stops with a diagnostic."""


class RunInterrupted(RuntimeError):
    """A run stopped by a signal after writing a checkpoint; ``signal_name`` says which."""

    def __init__(self, message: str, signal_name: str, folder):
        self.signal_name = signal_name
        self.folder = folder
        super().__init__(message)
