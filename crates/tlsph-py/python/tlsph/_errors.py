"""The exceptions of tlsph. Their message is the one the ``tlsph`` command prints after
``tlsph: `` for the same mistake or failure (docs/python.md)."""


class Error(Exception):
    """A tlsph error: a file that cannot be read or written, a measured trace without a
    pullback, and the base of the other tlsph exceptions."""


class CaseError(Error, ValueError):
    """A case that cannot be run as given: a TOML syntax error, an unknown key (with a
    suggestion), a value of the wrong type or out of range, an override that cannot be
    applied, or a case that needs more memory than there is. ``key`` is the dotted key the
    message names (``None`` where it names none)."""

    key = None


class UnstableError(Error, RuntimeError):
    """The run became unstable (the state of a particle is no longer physical). The outputs so
    far are kept; ``run`` holds them."""
