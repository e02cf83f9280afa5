"""Taichi initialisation, in one place.

Environment variables read once, at first use:

* ``TIVBI_ARCH``: ``cpu`` (default), ``cuda``, ``vulkan`` or ``gpu``.
* ``TIVBI_THREADS``: CPU threads for Taichi's parallel loops (default: all cores).

Every kernel module calls :func:`ensure` before it launches a kernel; importing
tivbi itself does not start Taichi (``tivbi --help`` stays fast).
"""

from __future__ import annotations

import contextlib
import functools
import gc
import os

from tivbi.errors import InputError

_ARCHES = ("cpu", "cuda", "vulkan", "gpu")
_state: dict = {}


def ensure() -> None:
    """Initialise Taichi with f64 defaults the first time it is called."""
    if _state:
        return
    arch_name = os.environ.get("TIVBI_ARCH", "cpu").strip().lower() or "cpu"
    if arch_name not in _ARCHES:
        raise InputError(f"TIVBI_ARCH={arch_name!r} is not one of {', '.join(_ARCHES)}")
    kwargs = {}
    if threads() is not None:
        kwargs["cpu_max_num_threads"] = threads()
    os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")
    import taichi as ti

    ti.init(
        arch=getattr(ti, arch_name),
        default_fp=ti.f64,
        default_ip=ti.i32,
        offline_cache=True,
        log_level=ti.WARN,
        **kwargs,
    )
    _state["arch"] = arch_name


def kernel(fn):
    """``ti.kernel(fn)``, and after its first call a collection of reference cycles:
    Taichi's compilation of a kernel (at its first call) leaves the arguments of that
    call in a cycle (its AST-transformer contexts) that only the cyclic collector
    frees, so the arrays of a first call (the element matrices and blocks of an
    assembly: 1.5 GiB at 1.26 M DOF) outlived it by minutes."""
    import taichi as ti  # the kernel modules have imported it already

    compiled = ti.kernel(fn)
    first_call = [True]

    @functools.wraps(fn)
    def launch(*args):
        out = compiled(*args)
        if first_call:
            first_call.clear()
            gc.collect()
        return out

    # Taichi's compiled-kernel handle, which operator.prepared_launch reads to launch
    # without per-call argument conversion (without it, that falls back to plain calls)
    launch._primal = compiled._primal
    return launch


def threads() -> int | None:
    """``TIVBI_THREADS`` as a positive int, None where unset (the libraries' defaults)."""
    text = os.environ.get("TIVBI_THREADS", "").strip()
    if not text:
        return None
    if not text.isdigit() or int(text) < 1:
        raise InputError(f"TIVBI_THREADS={text!r} must be a positive integer")
    return int(text)


def arch() -> str:
    """Name of the arch Taichi runs on (initialising it if needed)."""
    ensure()
    return _state["arch"]


def single_threaded_blas():
    """A context in which NumPy's BLAS (OpenBLAS, BLIS) runs on one thread: for loops
    that interleave small dense work with MKL PARDISO solves or Taichi kernels (time
    steps, Lanczos), where BLAS threads that spin after each call take the cores
    from the solver (1.5-2 x slower on 2 cores). MKL's own threads are not limited."""
    try:
        from threadpoolctl import ThreadpoolController

        return ThreadpoolController().select(internal_api=["openblas", "blis"]).limit(limits=1)
    except Exception:  # threadpoolctl missing or failing: run as is
        return contextlib.nullcontext()
