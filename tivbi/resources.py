"""Memory budget of a run: estimates are checked against it before allocating.

The limit is ``TIVBI_MEMORY_GB`` (GiB) if set, else 80 % of the memory available
when the process asks (``MemAvailable`` of /proc/meminfo; 80 % of the physical
memory where that is not readable).
"""

from __future__ import annotations

import os

from tivbi.errors import InputError, ResourceError

GIB = 1024.0**3
DEFAULT_FRACTION = 0.8


def available_bytes() -> float:
    """Memory the system can give this process now, bytes."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def memory_limit_bytes() -> float:
    """The memory a run may plan to use, bytes (see module doc)."""
    text = os.environ.get("TIVBI_MEMORY_GB")
    if text is not None:
        try:
            value = float(text)
        except ValueError:
            value = -1.0
        if not value > 0:
            raise InputError(f"TIVBI_MEMORY_GB = {text!r}: must be a positive number of GiB")
        return value * GIB
    return DEFAULT_FRACTION * available_bytes()


def check_memory(what: str, estimate_bytes: float, hint: str = "") -> None:
    """Refuse (ResourceError) ``what`` if its estimate exceeds the limit."""
    limit = memory_limit_bytes()
    if estimate_bytes > limit:
        raise ResourceError(
            f"{what} needs about {estimate_bytes / GIB:.2f} GiB, more than the {limit / GIB:.2f} GiB allowed "
            f"(TIVBI_MEMORY_GB, default 80 % of the available memory){'; ' + hint if hint else ''}"
        )
