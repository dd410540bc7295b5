r"""The condensed QP of §5.3 (eq. 50-51) as a least-distance problem.

The states see the controls :math:`u_k` of interval k only through the four
resultant components that drive them, :math:`\rho_k = (F_x, F_y, T_x, T_y) = W_k u_k`
(:math:`F_z` is fixed by eq. 44, :math:`T_z` drives nothing). The Hessian of eq. 50
is therefore a diagonal regularisation plus a coupling of rank 4N,

.. math::

    H = D + \mathcal{W}^\top Q \mathcal{W}, \quad g = \mathcal{W}^\top q, \qquad
    D = \mathrm{blkdiag}(d_k I), \quad \mathcal{W} = \mathrm{blkdiag}(W_k),

with :math:`Q` (4N, 4N) from the condensed dynamics. Per phase, the orthonormal
basis of a QR factorisation :math:`W_p^\top = Q_p [\hat R_p; 0]` separates the
directions that move :math:`\rho` from those that only redistribute forces between
contacts. With :math:`z_k = d_k^{1/2} Q_p^\top u_k` the regulariser is
:math:`\tfrac12 \|z\|^2` and :math:`\rho = \mathcal{R}^\top z_\rho`,
:math:`\mathcal{R} = \mathrm{blkdiag}(d_k^{-1/2} \hat R_p)`; the Cholesky factor
:math:`I + \mathcal{R} Q \mathcal{R}^\top = L L^\top` (4N, 4N) then gives
:math:`w = (L^\top z_\rho, z_\perp)` and

.. math::

    \min_w \tfrac12 \|w\|^2 + (L^{-1} \mathcal{R} q)^\top w_\rho
    \quad \text{s.t.} \quad l \leq M w \leq u, \qquad M = C T, \quad u = T w.

DAQP solves this form without factorising a Hessian, and M is cheap to form: a
contact row acts on one interval (its :math:`\perp` part is block-diagonal, its
:math:`\rho` part four rows of :math:`L^{-\top}`), a terminal row on :math:`\rho`
only. Handing DAQP the (n_u, n_u) Hessian instead costs ten times more: it
factorises it and forms :math:`C R^{-1}` without BLAS.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from scipy.linalg.lapack import dtrtri

__all__ = ["RHO", "LeastDistanceQP", "ResultantBasis", "least_distance_qp", "resultant_basis"]

RHO = 4  # resultant components that drive the horizontal dynamics, per interval


class ResultantBasis(NamedTuple):
    r"""A phase's controls in an orthonormal basis aligned with its resultant map.

    Attributes:
        rotation: (s, s) :math:`Q_p`; its first four columns span :math:`\mathrm{range}(W_p^\top)`.
        triangle: (4, 4) :math:`\hat R_p`, :math:`W_p Q_p = [\hat R_p^\top \; 0]`.
        equalities: (e, s) the phase's equality rows times :math:`Q_p`.
        inequalities: (r, s) its inequality rows times :math:`Q_p`.
    """

    rotation: np.ndarray
    triangle: np.ndarray
    equalities: np.ndarray
    inequalities: np.ndarray


def resultant_basis(
    resultant: np.ndarray, equalities: np.ndarray, inequalities: np.ndarray
) -> ResultantBasis:
    """Basis of a phase's controls from its (4, s) map to ρ and its constraint rows."""
    rotation, triangle = np.linalg.qr(resultant.T, mode="complete")
    return ResultantBasis(rotation, triangle[:RHO], equalities @ rotation, inequalities @ rotation)


class LeastDistanceQP(NamedTuple):
    r"""The problem in w and the map back to the stacked controls u.

    Attributes:
        f: (n_u,) linear cost; the Hessian is the identity.
        M: (r, n_u) constraint rows: the shared rows, every interval's equality rows,
            then every interval's inequality rows (intervals in order).
        factor: (4N, 4N) L.
        inverse: (4N, 4N) :math:`L^{-1}`.
        bases: per phase, its basis.
        counts: (P,) intervals per phase.
        scales: (N,) :math:`d_k^{-1/2}`.
    """

    f: np.ndarray
    M: np.ndarray
    factor: np.ndarray
    inverse: np.ndarray
    bases: tuple[ResultantBasis, ...]
    counts: np.ndarray
    scales: np.ndarray

    def _runs(self) -> list[tuple[ResultantBasis, slice, slice, slice]]:
        """Per phase: its basis, its intervals, its controls in u, its ⊥ part of w."""
        runs, k, u, perp = [], 0, 0, RHO * len(self.scales)
        for basis, count in zip(self.bases, self.counts, strict=True):
            size = len(basis.rotation)
            runs.append(
                (
                    basis,
                    slice(k, k + count),
                    slice(u, u + count * size),
                    slice(perp, perp + count * (size - RHO)),
                )
            )
            k, u, perp = k + count, u + count * size, perp + count * (size - RHO)
        return runs

    def controls(self, w: np.ndarray) -> np.ndarray:
        """u = T w."""
        n = len(self.scales)
        z_rho = (self.inverse.T @ w[: RHO * n]).reshape(n, RHO)
        u = np.empty(len(w))
        for basis, ks, us, perp in self._runs():
            z = np.hstack([z_rho[ks], w[perp].reshape(ks.stop - ks.start, -1)])
            u[us] = ((z @ basis.rotation.T) * self.scales[ks, None]).ravel()
        return u

    def coordinates(self, u: np.ndarray) -> np.ndarray:
        """w = T⁻¹ u (a warm start)."""
        n = len(self.scales)
        z_rho, w = np.empty((n, RHO)), np.empty(len(u))
        for basis, ks, us, perp in self._runs():
            size = len(basis.rotation)
            z = (u[us].reshape(-1, size) / self.scales[ks, None]) @ basis.rotation
            z_rho[ks] = z[:, :RHO]
            w[perp] = z[:, RHO:].ravel()
        w[: RHO * n] = self.factor.T @ z_rho.ravel()
        return w


def least_distance_qp(
    bases: Sequence[ResultantBasis],
    counts: np.ndarray,
    regularisation: np.ndarray,
    coupling: np.ndarray,
    linear: np.ndarray,
    shared_rows: np.ndarray,
) -> LeastDistanceQP:
    r"""Transform :math:`\tfrac12 u^\top H u + g^\top u` and the rows C into w.

    Args:
        bases: per phase, the basis of its controls.
        counts: (P,) intervals per phase; the phases' intervals are consecutive.
        regularisation: (N,) :math:`d_k > 0`.
        coupling: (4N, 4N) Q.
        linear: (4N,) q.
        shared_rows: (r_0, 4N) constraint rows on ρ (e.g. the terminal state).
    """
    n = len(regularisation)
    scales = 1.0 / np.sqrt(regularisation)
    phase = np.repeat(np.arange(len(bases)), counts)
    blocks = np.array([bases[int(p)].triangle for p in phase]) * scales[:, None, None]
    diagonal = np.zeros((n, RHO, n, RHO))  # 𝓡, block-diagonal
    diagonal[np.arange(n), :, np.arange(n), :] = blocks
    R = diagonal.reshape(RHO * n, RHO * n)
    factor = np.linalg.cholesky(np.eye(RHO * n) + R @ coupling @ R.T)
    inverse, _ = dtrtri(factor, lower=1)
    # z_ρ = L⁻ᵀ w_ρ: the ρ columns of a row are its z_ρ coefficients times L⁻ᵀ
    inverse_rows = inverse.T.reshape(n, RHO, RHO * n)  # rows of L⁻ᵀ, per interval
    widths = np.array([len(b.rotation) - RHO for b in bases])  # ⊥ controls per interval
    perp = RHO * n + np.concatenate([[0], np.cumsum(widths[phase])]).astype(int)
    local = [(b.equalities, b.inequalities) for b in bases]
    heights = [len(shared_rows)] + [
        sum(len(rows[group]) * c for rows, c in zip(local, counts, strict=True)) for group in (0, 1)
    ]
    M = np.zeros((sum(heights), int(perp[-1])))
    M[: len(shared_rows), : RHO * n] = shared_rows @ R.T @ inverse.T
    row = len(shared_rows)
    for group in (0, 1):  # equality rows of every interval, then inequality rows
        k = 0
        for rows, count, width in zip((r[group] for r in local), counts, widths, strict=True):
            ks, height = np.arange(k, k + count), count * len(rows)
            scaled = scales[ks, None, None] * rows  # (count, r, s)
            M[row : row + height, : RHO * n] = (scaled[:, :, :RHO] @ inverse_rows[ks]).reshape(
                height, -1
            )
            # the ⊥ part is block-diagonal: interval k's rows on its own ⊥ controls
            i = row + np.arange(height).reshape(count, len(rows), 1)
            j = perp[k] + width * np.arange(count)[:, None, None] + np.arange(width)
            M[i, j] = scaled[:, :, RHO:]
            row, k = row + height, k + count
    f = np.zeros(M.shape[1])
    f[: RHO * n] = inverse @ (R @ linear)
    return LeastDistanceQP(f, M, factor, inverse, tuple(bases), np.asarray(counts), scales)
