"""The Taichi CSR product (tivbi.fem.sparse_kernels) against SciPy's."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tivbi import presets
from tivbi.fem.sparse_kernels import ParallelCSR


def test_parallel_csr_equals_scipy_on_the_girder_mass_to_1e_14():
    m = presets.bridge("paper", h=1.0).system().mass()
    x = np.cos(np.arange(m.shape[0]) * 0.37)
    expected = m @ x
    assert np.abs(ParallelCSR(m) @ x - expected).max() <= 1e-14 * np.abs(expected).max()


def test_parallel_csr_handles_empty_rows_and_rectangular_shapes_exactly():
    a = sp.csr_matrix(np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 0.0], [1.5, 0.0, -4.0], [0.0, 0.0, 0.0]]))
    x = np.array([1.0, -2.0, 0.5])
    assert np.array_equal(ParallelCSR(a) @ x, a @ x)


def test_parallel_csr_refuses_a_vector_of_the_wrong_length():
    with pytest.raises(ValueError, match="does not match the matrix"):
        ParallelCSR(sp.eye(4, format="csr")) @ np.ones(3)


def test_parallel_csr_block_product_equals_scipy_bit_for_bit_and_serves_as_a_scipy_operator():
    """A block x (n, 4) multiplied on both cores equals SciPy's product exactly (each
    row summed in the stored order); an empty block gives an empty result; through
    aslinearoperator (as ARPACK takes M) the product is the same."""
    m = presets.bridge("paper", h=1.0).system().mass()
    x = np.cos(np.arange(4 * m.shape[0]).reshape(-1, 4) * 0.37)
    pm = ParallelCSR(m)
    assert np.array_equal(pm @ x, m @ x)
    assert (pm @ np.zeros((m.shape[0], 0))).shape == (m.shape[0], 0)
    op = spla.aslinearoperator(pm)
    assert np.array_equal(op @ x[:, 0], m @ x[:, 0])
    with pytest.raises(ValueError, match="does not match the matrix"):
        pm @ np.ones((3, 2))
