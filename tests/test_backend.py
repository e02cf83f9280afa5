"""tivbi.backend: Taichi kernels made by backend.kernel release their arguments."""

import weakref

import numpy as np
import taichi as ti

from tivbi import backend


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
