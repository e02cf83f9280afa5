"""tivbi: vehicle-bridge interaction on dense shell finite-element bridges."""

import os as _os

_os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")  # no banner; tivbi.backend reports the arch
__version__ = "0.2.0"
