"""Error types of bad input: what the user can fix.

The command line reports these (and only these) without a traceback, exit status
2; every other exception is a bug in tivbi and prints its traceback. Messages
name the field, the value and what is accepted (and the file, where there is one).
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: a field, a value or a file the user gave."""


class SingularModelError(InputError):
    """The model cannot be solved: a rigid-body motion or a mechanism is free, or a
    part of the mesh is not connected to the supports."""


class ResourceError(InputError):
    """The run would not fit in the memory (or step budget) allowed; the message
    gives the estimate and the limit."""


class ExplicitInstabilityError(InputError):
    """Explicit integration is (or became) unstable at the requested step."""


class CorruptFileError(InputError):
    """A stored file could not be read (truncated or from another program)."""
