"""tivbi.backend: Taichi kernels made by backend.kernel release their arguments and keep the prepared launch."""

import weakref

import numpy as np
import taichi as ti

from tivbi import backend
from tivbi.fem.operator import prepared_launch


@backend.kernel
def _scale(a: ti.types.ndarray(dtype=ti.f64, ndim=1), factor: ti.f64):
    for i in range(a.shape[0]):
        a[i] *= factor


def test_kernel_first_call_compiles_and_leaves_no_reference_to_its_arrays_exactly():
    """Taichi's compilation at a kernel's first call holds the call's arrays in a
    reference cycle; backend.kernel frees them with the call, so an array deleted
    after it is gone at once, and the kernel computes what it should (exactly)."""
    backend.ensure()
    for _ in range(2):  # the first call compiles, the second reuses the kernel
        a = np.arange(5.0)
        alive = weakref.ref(a)
        _scale(a, 2.0)
        assert np.array_equal(a, 2.0 * np.arange(5.0))
        del a
        assert alive() is None


@backend.kernel
def _double(a: ti.types.ndarray(dtype=ti.f64, ndim=1)):
    for i in range(a.shape[0]):
        a[i] *= 2.0


def test_kernel_made_by_backend_kernel_takes_the_prepared_launch_fast_path_exactly():
    """prepared_launch reads the compiled kernel's handle through backend.kernel's
    wrapper, so it launches without Taichi's per-call argument conversion (not the
    plain-call fallback), and each launch doubles the array exactly."""
    backend.ensure()
    a = np.arange(4.0)
    launch = prepared_launch(_double, a)  # one ordinary call to compile: a x 2
    assert launch.__name__ == "fast"
    launch()
    assert np.array_equal(a, 4.0 * np.arange(4.0))
