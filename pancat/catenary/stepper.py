"""Implicit time stepping of one plane: Newmark average acceleration or HHT-alpha.

Equation about the static state (u displacement [m, rad] of the free DOFs):

    M a_{n+1} + (1+al)(C v_{n+1} + K u_{n+1}) - al (C v_n + K u_n) = (1+al) f_{n+1} - al f_n,

C = alpha_R M + beta_R K, HHT parameters al in [-1/3, 0] with beta = (1-al)^2/4,
gamma = 1/2 - al (al = 0: Newmark average acceleration, energy conserving). The effective
matrix K_eff = s_M M + s_K K is factorised once (LAPACK banded Cholesky). Writing the
history terms as M w1 + K w2 and K w2 = (K_eff w2 - s_M M w2)/s_K, a step costs one banded
solve and one banded product with M:

    u_{n+1} = w2/s_K + K_eff^-1 (F + M w3),   w3 = w1 - (s_M/s_K) w2,

and about a dozen in-place BLAS vector updates (no temporaries). Subnormal floats (decaying
waves) are flushed to zero every ``flush_interval`` steps.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import blas

from pancat.catenary.banded import SUBNORMAL_GUARD, BandedCholesky, band_matvec


def scheme_parameters(scheme: str, hht_alpha: float) -> tuple[float, float, float]:
    """(al, beta, gamma) of 'newmark' (average acceleration) or 'hht'."""
    if scheme == "newmark":
        return 0.0, 0.25, 0.5
    if scheme == "hht":
        if not -1.0 / 3.0 <= hht_alpha <= 0.0:
            raise ValueError(f"hht_alpha must be in [-1/3, 0], got {hht_alpha}")
        return hht_alpha, (1.0 - hht_alpha) ** 2 / 4.0, 0.5 - hht_alpha
    raise ValueError(f"scheme must be 'newmark' or 'hht', got {scheme!r}")


class PlaneStepper:
    """State and step of one plane.

    State buffers have one padding slot at the end that stays 0, so that index -1 (a
    constrained DOF) reads as zero: ``u_full[:n]`` is the state.

    Args:
        mass_band, stiffness_band: lower band storage, shape (kd + 1, n).
        dt: time step [s]; rayleigh: (alpha [1/s], beta [s]); scheme, hht_alpha: see above.
        u0: initial displacement about the design state, shape (n,) or None.
    """

    def __init__(self, mass_band: np.ndarray, stiffness_band: np.ndarray, dt: float,
                 rayleigh: tuple[float, float], scheme: str, hht_alpha: float,
                 u0: np.ndarray | None = None, flush_interval: int = 100) -> None:
        al, be, ga = scheme_parameters(scheme, hht_alpha)
        ar, br = rayleigh
        self.n = n = mass_band.shape[1]
        self.dt, self.al, self.beta, self.gamma = dt, al, be, ga
        a0, cu = 1.0 / (be * dt * dt), ga / (be * dt)
        self.a0, self.cu = a0, cu
        self.s_m = a0 + (1.0 + al) * cu * ar
        self.s_k = (1.0 + al) * (1.0 + cu * br)
        kd = max(mass_band.shape[0], stiffness_band.shape[0])
        self.m_band = _pad_band(mass_band, kd)
        keff = self.s_m * self.m_band + self.s_k * _pad_band(stiffness_band, kd)
        self.factor = BandedCholesky(keff, "effective stiffness")
        self._coefficients(ar, br)
        self.u_full, self.v_full, self.a_full = (np.zeros(n + 1) for _ in range(3))
        self.a_new_full = np.zeros(n + 1)
        self.u, self.v, self.a = self.u_full[:n], self.v_full[:n], self.a_full[:n]
        self.a_new = self.a_new_full[:n]
        self.y = np.zeros(n)
        self.w = np.zeros(n)
        self.f_ext = np.zeros(n)   # distributed loads (set by the owner)
        self.f_prev = np.zeros(n)  # HHT: total load of the previous step
        self.f_now = np.zeros(n)
        self._abs, self._mask = np.zeros(n), np.zeros(n, dtype=bool)
        self.flush_interval, self.steps = flush_interval, 0
        if u0 is not None:
            self.u[:] = u0

    def _coefficients(self, ar: float, br: float) -> None:
        dt, al, be, ga, a0, cu = self.dt, self.al, self.beta, self.gamma, self.a0, self.cu
        ustar = np.array([1.0, dt, dt * dt * (0.5 - be)])
        vstar = np.array([0.0, 1.0, (1.0 - ga) * dt])
        hist = cu * ustar - vstar
        w2 = (1 + al) * br * hist + al * br * np.array([0, 1, 0]) + al * np.array([1, 0, 0])
        w1 = a0 * ustar + (1 + al) * ar * hist + al * ar * np.array([0, 1, 0])
        self.c_w3 = w1 - (self.s_m / self.s_k) * w2
        self.c_anew = a0 * (w2 / self.s_k - ustar)      # a_new = a0 y + c_anew . (u, v, a)
        self.c_u_old = ustar[1:]                        # u += dt v + dt^2 (1/2 - beta) a
        self.c_u_new = be * dt * dt                     # ... + beta dt^2 a_new
        self.c_v_old, self.c_v_new = (1.0 - ga) * dt, ga * dt

    def begin(self) -> np.ndarray:
        """Start a step: returns the right-hand-side buffer holding the distributed loads.

        The owner adds point loads to it (via `add_load`) before calling `finish`.
        """
        np.copyto(self.f_now, self.f_ext)
        return self.f_now

    def finish(self) -> None:
        """Solve the step (taut model); the owner may correct it with `correct`."""
        u, v, a, w, y = self.u, self.v, self.a, self.w, self.y
        c3, ca = self.c_w3, self.c_anew
        np.multiply(u, c3[0], out=w)
        blas.daxpy(v, w, a=c3[1])
        blas.daxpy(a, w, a=c3[2])
        if self.al == 0.0:
            np.copyto(y, self.f_now)
        else:
            np.multiply(self.f_now, 1.0 + self.al, out=y)
            blas.daxpy(self.f_prev, y, a=-self.al)
            self.f_now, self.f_prev = self.f_prev, self.f_now
        band_matvec(self.m_band, w, y, 1.0, 1.0)
        self.factor.solve_inplace(y)
        an = self.a_new
        np.multiply(y, self.a0, out=an)
        blas.daxpy(u, an, a=ca[0])
        blas.daxpy(v, an, a=ca[1])
        blas.daxpy(a, an, a=ca[2])
        blas.daxpy(v, u, a=self.c_u_old[0])
        blas.daxpy(a, u, a=self.c_u_old[1])
        blas.daxpy(an, u, a=self.c_u_new)
        blas.daxpy(a, v, a=self.c_v_old)
        blas.daxpy(an, v, a=self.c_v_new)
        self.a_full, self.a_new_full = self.a_new_full, self.a_full
        self.a, self.a_new = an, a
        self.steps += 1

    def correct(self, lo: int, hi: int, direction: np.ndarray, amount: float) -> None:
        """Add ``amount * direction`` (a precomputed K_eff^-1 b on DOFs lo:hi) to u, a, v."""
        blas.daxpy(direction, self.u[lo:hi], a=amount)
        blas.daxpy(direction, self.a[lo:hi], a=self.a0 * amount)
        blas.daxpy(direction, self.v[lo:hi], a=self.cu * amount)

    def end(self) -> None:
        """End a step (after any correction): flush subnormals every flush_interval steps."""
        if self.steps % self.flush_interval == 0:
            self.flush_subnormals()

    def flush_subnormals(self) -> None:
        """Set |x| < SUBNORMAL_GUARD to 0 in u, v, a (keeps denormals out of the solve)."""
        for x in (self.u, self.v, self.a):
            np.abs(x, out=self._abs)
            np.less(self._abs, SUBNORMAL_GUARD, out=self._mask)
            np.copyto(x, 0.0, where=self._mask)


def _pad_band(ab: np.ndarray, kd1: int) -> np.ndarray:
    if ab.shape[0] == kd1:
        return np.asfortranarray(ab)
    out = np.zeros((kd1, ab.shape[1]), order="F")
    out[: ab.shape[0]] = ab
    return out
