"""Droppers that go slack: low-rank (Woodbury) correction of a fixed factorisation.

The linear model keeps every dropper taut (axial spring k, preload F0). A slack dropper
carries no force, which is the taut model plus an extra force ``c_j b_j`` that cancels the
dropper's (elastic + damping) force, ``b_j = e_messenger - e_contact``. With the matrix A
factorised once (K for statics, K_eff for time steps) and ``Z = A^-1 B``,
``G = B^T Z`` precomputed for all droppers, the corrected solution is

    u = u_lin + sum_{j in S} c_j Z_j,   (I - diag(s k_S) G_SS) c = h_S,

where u_lin is the taut solution and s the factor of K in A (1 for statics, s_K of the
integrator). Each Z_j is stored on the window where it exceeds roundoff (`_window`): in a
time step, K_eff is dominated by the mass term and Z_j spans ~50 m, so memory and the
correction cost do not grow with the line's length. The slack set S and the amplitudes
follow from a small linear complementarity problem on the dropper forces
(`SlackDroppers.active_set`); no refactorisation, and a step with slack droppers costs
3 |S| short axpys in the integrator.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from pancat.catenary.banded import SUBNORMAL_GUARD, BandedCholesky
from pancat.errors import ModelError

_MAX_ACTIVE_SET_ITER = 50
_BLOCK = 64            # droppers solved per block (bounds the precomputation's memory)
_WINDOW_REL = 1e-17    # Z_j entries below this fraction of max|Z_j| are dropped (roundoff)


class SlackDroppers:
    """Solves of the dropper vectors for one factorised matrix (made at their first use).

    Args:
        factor: Cholesky factor of A, size n.
        messenger_dof, contact_dof: free DOFs of each dropper's ends, shape (n_d,) each.
        preload_N: dropper tension F0 in the reference state, shape (n_d,).
        stiffness_N_per_m: axial stiffness k, shape (n_d,).
        stiffness_factor: s, the factor of K in A.
    """

    def __init__(self, factor: BandedCholesky, messenger_dof: np.ndarray,
                 contact_dof: np.ndarray, preload_N: np.ndarray, stiffness_N_per_m: np.ndarray,
                 stiffness_factor: float):
        nd = messenger_dof.size
        if np.any(messenger_dof < 0) or np.any(contact_dof < 0):
            raise ModelError("a dropper ends on a constrained DOF")
        self._factor = factor
        self._g = np.zeros((nd, nd))
        self._solved = np.zeros(nd, dtype=bool)
        self._windows: list[tuple[int, int, np.ndarray] | None] = [None] * nd
        self.mdof, self.cdof = messenger_dof, contact_dof
        self.f0, self.k = preload_N, stiffness_N_per_m
        self.s = stiffness_factor
        self.n = nd
        self.force = np.empty(nd)
        self._gather = np.empty(nd)
        self.slack = np.zeros(nd, dtype=bool)
        self.sk = self.s * self.k
        self._mask = np.zeros(nd, dtype=bool)
        self._tol = 1e-9 * max(float(np.max(np.abs(preload_N), initial=0.0)), 1.0)

    @property
    def g(self) -> np.ndarray:
        """G = B^T A^-1 B [m/N], (n_d, n_d), every column solved (the array itself)."""
        self._solve(np.flatnonzero(~self._solved))
        return self._g

    @property
    def windows(self) -> list[tuple[int, int, np.ndarray]]:
        """(lo, hi, Z_j[lo:hi]) of every dropper's A^-1 b_j (`_window`)."""
        self._solve(np.flatnonzero(~self._solved))
        return cast(list[tuple[int, int, np.ndarray]], self._windows)

    def window(self, j: int) -> tuple[int, int, np.ndarray]:
        """(lo, hi, Z_j[lo:hi]) of dropper j, solved if it was not."""
        if not self._solved[j]:
            self._solve(np.array([j]))
        return cast(tuple[int, int, np.ndarray], self._windows[j])

    def columns(self, cols: np.ndarray) -> np.ndarray:
        """The columns `G[:, cols]` [m/N], (n_d, len(cols)), solved if they were not."""
        cols = np.asarray(cols)
        self._solve(cols[~self._solved[cols]])
        return self._g[:, cols]

    def _solve(self, missing: np.ndarray) -> None:
        """Solve A^-1 b_j of the droppers `missing` (not solved yet).

        A column is solved at its first use: a static state needs those of its slack
        droppers only (often none or one), a time step all of them (the integrators ask
        for `windows` before the first step). The solves go by blocks of droppers through
        LAPACK's multi-right-hand-side dpbtrs, which solves each column on its own: the
        same bits whatever the blocks."""
        n = self._factor.n
        for start in range(0, missing.size, _BLOCK):
            block = missing[start : start + _BLOCK]
            b = np.zeros((n, block.size), order="F")
            b[self.mdof[block], np.arange(block.size)] = 1.0
            b[self.cdof[block], np.arange(block.size)] = -1.0
            z = self._factor.solve_inplace(b)
            self._g[:, block] = z[self.mdof] - z[self.cdof]
            for i, j in enumerate(block.tolist()):
                self._windows[j] = _window(z[:, i])
            self._solved[block] = True

    def elongation(self, u: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Dropper elongations b^T u [m] into out, shape (n_d,)."""
        np.take(u, self.mdof, out=out)
        np.take(u, self.cdof, out=self._gather)
        np.subtract(out, self._gather, out=out)
        return out

    def elastic_force(self, u: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Taut-model elastic force F0 + k b^T u [N] into out, shape (n_d,)."""
        self.elongation(u, out)
        np.multiply(out, self.k, out=out)
        np.add(out, self.f0, out=out)
        return out

    def active_set(self, taut_force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Slack set and removed compression for the taut model's dropper forces.

        Solves the linear complementarity problem p = q + W mu >= 0, mu >= 0, p.mu = 0 with
        q the taut forces [N] (elastic + damping), W = I - s diag(k) G, p the actual dropper
        forces and mu the compression removed from the slack droppers. W is a P-matrix
        (removing droppers leaves a positive-definite system), so Murty's least-index
        principal pivoting terminates with the unique solution.

        Args:
            taut_force: q, shape (n_d,).

        Returns:
            (S indices of the slack droppers, mu_S [N]); the actual forces are in
            ``self.force``.
        """
        q, p = taut_force, self.force
        tol = self._tol
        mask = self._mask
        np.less(q, -tol, out=mask)
        mask |= self.slack  # warm start from the previous slack set
        for _ in range(_MAX_ACTIVE_SET_ITER * max(self.n, 1)):
            slack = np.flatnonzero(mask)
            np.copyto(p, q)
            if slack.size == 0:
                return slack, np.zeros(0)
            g_s = self.columns(slack)
            mu = self._removed_compression(slack, q, g_s)
            p -= self.sk * (g_s @ mu)
            p[slack] += mu
            bad_out = np.flatnonzero((p < -tol) & ~mask)
            bad_in = slack[mu < -tol]
            if bad_in.size == 0 and bad_out.size == 0:
                p[slack] = 0.0
                return slack, mu
            j = min(bad_in.min(initial=self.n), bad_out.min(initial=self.n))
            mask[j] = not mask[j]
        raise ModelError("slack droppers: complementarity pivoting did not terminate")

    def _removed_compression(self, slack: np.ndarray, q: np.ndarray, g_s: np.ndarray
                             ) -> np.ndarray:
        """mu_S solving W_SS mu_S = -q_S (scalar division for one slack dropper);
        g_s = G[:, S]."""
        if slack.size == 1:
            j = slack[0]
            return np.array([-q[j] / (1.0 - self.sk[j] * g_s[j, 0])])
        w_ss = np.eye(slack.size) - self.sk[slack, None] * g_s[slack, :]
        return np.linalg.solve(w_ss, -q[slack])


def _window(z: np.ndarray) -> tuple[int, int, np.ndarray]:
    """(lo, hi, z[lo:hi]) of a precomputed solve: the span where |z| exceeds roundoff.

    The effective matrix of a time step is dominated by M / (beta dt^2), so its solves
    decay within a few tens of metres: the window is short and a correction cheap. For the
    static stiffness the window is the whole line.
    """
    a = np.abs(z)
    keep = np.nonzero(a > max(_WINDOW_REL * a.max(), SUBNORMAL_GUARD))[0]
    lo, hi = int(keep[0]), int(keep[-1]) + 1
    return lo, hi, np.ascontiguousarray(z[lo:hi])
