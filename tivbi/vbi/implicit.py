"""Full-order bridge (all free DOFs) for the coupled Newmark integrator.

The bridge's effective matrix Kh = K + a0 M + a1 C is constant for a fixed step:
it is factorised once (by the model's FreeSystem). The wheels only touch the deck
DOFs under their paths (the set S); the Woodbury terms need Kh^-1 on S x S only,
computed once (PARDISO: the inverse of its Schur complement on S, before Kh is
factorised, so one factor is held at a time; else multi-RHS solves keeping just the
rows at S): memory O(factor + |S|^2). Each step then needs two solves: the bridge's own motion
x0 = Kh^-1 r_b and its response Kh^-1 B P to the tyre forces P.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from tivbi.fem import FreeSystem
from tivbi.fem.stress import LinearRows
from tivbi.vbi.deck import DeckPoints
from tivbi.vbi.newmark import Coupling, coefficients


class ImplicitBridge:
    """A :class:`tivbi.vbi.newmark.NewmarkBridge` on every free DOF of ``system``;
    Rayleigh damping C = alpha M + beta K (alpha 1/s, beta s)."""

    def __init__(
        self,
        system: FreeSystem,
        dt_s: float,
        wheels: DeckPoints,
        outputs: LinearRows,
        rayleigh=(0.0, 0.0),
        lumped: bool = False,
    ):
        index = system.index
        self._system = system
        K, M = system.stiffness, system.mass(lumped)
        alpha, beta = rayleigh
        self._M, self._C = M, (alpha * M + beta * K) if (alpha or beta) else None
        a0, a1 = coefficients(dt_s)[:2]
        # Kh = (1 + a1 beta) K + (a0 + a1 alpha) M
        self._coefs = (1.0 + a1 * beta, a0 + a1 * alpha, lumped)
        self.n_free = system.n
        # wheel DOFs in free numbering; fixed DOFs drop out (zero weight)
        wdof = index[wheels.dofs]
        keep = wdof >= 0
        self._S, local = np.unique(np.where(keep, wdof, -1), return_inverse=True)
        local = local.reshape(wdof.shape)
        if self._S.size and self._S[0] == -1:  # the 'fixed' placeholder
            self._S = self._S[1:]
            local = local - 1
        self._local = np.where(keep, local, 0)
        self._w = np.where(keep, wheels.weights, 0.0)
        self._ws = np.where(keep, wheels.slopes, 0.0)
        self._kinv_ss = system.flexibility(self._S, *self._coefs)  # Kh^-1 on S x S
        self._lu = system.factor(*self._coefs)  # after: PARDISO's Schur factor is freed by then
        odof = index[outputs.dofs]
        self._odof = np.where(odof >= 0, odof, 0)
        self._ow = np.where(odof >= 0, outputs.weights, 0.0)
        self.n_outputs = len(self._ow)

    def zero_state(self):
        z = np.zeros(self.n_free)
        return z, z.copy(), z.copy()

    def history(self, u, ud, udd, g, h):
        return g[0] * u + g[1] * ud + g[2] * udd, h[0] * u + h[1] * ud + h[2] * udd

    def newmark_rhs(self, gu, hu):
        r = self._M @ gu
        return r if self._C is None else r + self._C @ hu

    def solve(self, rhs):
        return self._lu.solve(rhs)

    def _on_s(self, weights: np.ndarray, step: int) -> np.ndarray:
        """(W, |S|) the wheels' weights scattered onto the S numbering."""
        loc = self._local[step]
        out = np.zeros((len(loc), len(self._S)))
        np.add.at(out, (np.repeat(np.arange(len(loc)), loc.shape[1]), loc.ravel()), weights.ravel())
        return out

    def coupling(self, step: int) -> Coupling:
        bs, bss = self._on_s(self._w[step], step), self._on_s(self._ws[step], step)
        kb = self._kinv_ss @ bs.T  # (Kh^-1 B) at S
        n_w = len(bs)
        return Coupling(self._sparse(bs), self._sparse(bss), bs @ kb, bss @ kb, np.zeros((n_w, n_w)))

    def _sparse(self, on_s: np.ndarray) -> sp.csr_matrix:
        """(W, |S|) -> (W, n_free) sparse, columns at S."""
        coo = sp.coo_matrix(on_s)
        return sp.csr_matrix((coo.data, (coo.row, self._S[coo.col])), shape=(on_s.shape[0], self.n_free))

    def respond(self, forces, step: int):
        loc, w = self._local[step], self._w[step]
        rhs = np.zeros(self.n_free)
        np.add.at(rhs, self._S[loc.ravel()], (w * forces[:, None]).ravel())
        return self._lu.solve(rhs)

    def outputs(self, u, forces, step):
        return np.einsum("ok,ok->o", self._ow, u[self._odof])

    def output_accelerations(self, udd):
        return self.outputs(udd, None, 0)

    def full_field(self, u, forces=None, step=None):
        return self._system.expand(u)
