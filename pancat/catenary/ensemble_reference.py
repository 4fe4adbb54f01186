"""Reference ensemble integrator: the `EnsembleIntegrator` API over N `CatenaryIntegrator`s.

    cat = ReferenceEnsembleIntegrator(model, dt, statics=[s0, s1])   # N = 2 members
    cat.contact_wire(x, out)              # x (N, P) -> out (N, P, 6)
    cat.set_contact_loads(x, fz, fy)      # (N, P) each
    cat.step(active)                      # active (N,) bool: frozen members cost nothing

Each member is today's `CatenaryIntegrator` (LAPACK banded Cholesky, BLAS products), so a
member's arithmetic does not depend on the others: it is the reference and the fallback of
the compiled `pancat.catenary.ensemble.EnsembleIntegrator` (same API, `path` "reference").
`member(k)` returns member k's integrator, which has the whole readout API.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from pancat.catenary.integrator import CatenaryIntegrator
from pancat.catenary.model import CatenaryModel


class ReferenceEnsembleIntegrator:
    """N catenary members stepped one after the other (see module docstring).

    Args:
        model: the shared catenary model.
        dt: time step [s].
        statics: start state of each member (`StaticState` or None for the design state);
            N = len(statics).
        scheme, hht_alpha, slack_droppers, flush_interval: as `CatenaryIntegrator`.
        path: accepted for API compatibility; this class is always "reference".
        integrators: prebuilt integrators to wrap instead (then `statics` is ignored).
    """

    path = "reference"

    def __init__(self, model: CatenaryModel, dt: float, statics: Sequence[Any] = (),
                 scheme: str = "newmark", hht_alpha: float = -0.05,
                 slack_droppers: bool | None = None, flush_interval: int = 100,
                 path: str = "auto", integrators: Sequence[CatenaryIntegrator] | None = None):
        if integrators is None:
            integrators = [CatenaryIntegrator(model, dt, scheme, hht_alpha, s, slack_droppers,
                                              flush_interval) for s in statics]
        if not integrators:
            raise ValueError("an ensemble needs at least one member")
        self.members = list(integrators)
        self.n_members = len(self.members)
        first = self.members[0]
        self.model, self.dt = first.model, first.dt
        self.planes = tuple(first.planes)
        self.steady_arm_x = first.steady_arm_x
        self.wire_x = first.wire_x
        self._lateral = "lateral" in first.planes
        self._xs: list[list[float]] = [[] for _ in self.members]

    @property
    def time_s(self) -> float:
        """Time of the first member [s] (all members step together)."""
        return float(self.members[0].time_s)

    def member(self, k: int) -> CatenaryIntegrator:
        """Member k's integrator (readout API of `CatenaryIntegrator`)."""
        return self.members[k]

    def set_contact_loads(self, x: np.ndarray, fz: np.ndarray,
                          fy: np.ndarray | None = None) -> None:
        """Point forces on each member's contact wire, (N, P) each [m, N], replacing the last.

        A pantograph with fz = fy = 0 adds nothing (its x may be anything finite).
        """
        lateral = fy is not None and self._lateral
        for k, cat in enumerate(self.members):
            xs, zs = x[k].tolist(), fz[k].tolist()
            ys = fy[k].tolist() if lateral and fy is not None else None
            cat.set_point_loads(xs, zs, ys)

    def contact_wire(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Contact-wire kinematics at x (N, P) into out (N, P, 6): z, y, dz/dt, dy/dt,
        dz/dx, dy/dx [m, m/s, -] (absolute z, y incl. stagger)."""
        n_p = x.shape[1]
        for k, cat in enumerate(self.members):
            for p in range(n_p):
                out[k, p] = cat.contact_wire_at(float(x[k, p]))
        return out

    def set_distributed_loads(self, wire: str, qz: np.ndarray | None,
                              qy: np.ndarray | None) -> None:
        """Per-member loads per length [N/m] at the stations, (N, n_s) each or None."""
        for k, cat in enumerate(self.members):
            cat.set_distributed_loads(wire, None if qz is None else qz[k],
                                      None if qy is None else qy[k])

    def wire_state(self, wire: str, y: np.ndarray, z: np.ndarray, dy_dt: np.ndarray,
                   dz_dt: np.ndarray) -> None:
        """Absolute node y, z [m] and rates [m/s] of a wire, (N, n_s) each."""
        for k, cat in enumerate(self.members):
            cat.wire_state(wire, y[k], z[k], dy_dt[k], dz_dt[k])

    def step(self, active: np.ndarray | None = None) -> None:
        """Advance the active members (all when None) by dt; the others stay frozen."""
        for k, cat in enumerate(self.members):
            if active is None or active[k]:
                cat.step()

    def steady_arm_uplift(self, out: np.ndarray) -> np.ndarray:
        """Absolute steady-arm uplift of each member [m] into out, (N, n_arms)."""
        for k, cat in enumerate(self.members):
            cat.steady_arm_uplift(out=out[k])
        return out

    def dropper_forces(self, out: np.ndarray) -> np.ndarray:
        """Dropper forces of each member [N] into out, (N, n_d)."""
        for k, cat in enumerate(self.members):
            cat.dropper_forces(out[k])
        return out
