"""Static states of a built model under extra loads (mean wind, point forces).

The design state (form-finding, `statics`) is the reference: its displacement is zero.
`static_state` adds loads on top of it (a mean distributed wind load per wire, point
forces on the contact wire) and solves K u = f with droppers that go slack (the same
complementarity correction as the integrator, on the factorised K). The result can start a
dynamic run (`CatenaryIntegrator(model, dt, static=state)`), which is then at rest if the
caller keeps applying the same loads.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pancat.catenary import assembly as asm
from pancat.catenary.banded import BandedCholesky
from pancat.catenary.droppers import SlackDroppers
from pancat.catenary.loads import model_stencil
from pancat.catenary.model import CatenaryModel

_WIRE = {"contact": asm.CONTACT, "messenger": asm.MESSENGER}


@dataclass(frozen=True)
class StaticState:
    """A static state about the design state.

    Attributes:
        u: per simulated plane ("vertical", "lateral"), displacement of the free DOFs
            [m, rad], shape (n,).
        slack: dropper is slack, shape (n_d,).
        dropper_force_N: dropper tensions [N], shape (n_d,).
        residual: |K u - f - f_slack| / |f| (0 for no load).
        design_residual: residual of the design state in the assembled model.
    """

    u: dict[str, np.ndarray]
    slack: np.ndarray
    dropper_force_N: np.ndarray
    residual: float
    design_residual: float


class StaticSolver:
    """Factorised static stiffness of a model, reusable for many load cases.

    Raises:
        ModelError: singular or indefinite stiffness (e.g. no supports).
    """

    def __init__(self, model: CatenaryModel):
        self.model = model
        self.factors = {"vertical": BandedCholesky(model.vertical.stiffness_band,
                                                   "static stiffness (vertical)")}
        if model.lateral is not None:
            self.factors["lateral"] = BandedCholesky(model.lateral.stiffness_band,
                                                     "static stiffness (lateral)")
        st = model.geometry.dropper_station
        f = model.vertical.free_of_full
        self.mdof, self.cdof = f[asm.full_dof(st, 1)], f[asm.full_dof(st, 0)]
        self.slack = None
        if model.spec.droppers.slack and st.size:
            self.slack = SlackDroppers(self.factors["vertical"], self.mdof, self.cdof,
                                       model.design.dropper_force_N,
                                       model.dropper_stiffness_N_per_m, 1.0)
        self.stencils = {(name, w): model_stencil(model, name, w)
                         for name in self._planes() for w in (0, 1)}

    def _planes(self) -> dict[str, Any]:
        m = self.model
        return {"vertical": m.vertical} | ({"lateral": m.lateral} if m.lateral else {})

    def load_vectors(self, wire_loads: Mapping[Any, Any] | None = None,
                     point_loads: Sequence[Any] = ()) -> dict[str, np.ndarray]:
        """Consistent load vectors per plane [N, N m], shapes (n,).

        Args:
            wire_loads: {"contact"|"messenger": (qz, qy)} loads per length [N/m] at the
                stations (each (n_s,) or None).
            point_loads: iterable of (x [m], fz [N], fy [N]) on the contact wire.

        Raises:
            ValueError: lateral loads on a model without the lateral plane.
        """
        planes = self._planes()
        f = {name: np.zeros(p.n_dof) for name, p in planes.items()}
        for wire, (qz, qy) in (wire_loads or {}).items():
            for name, q in (("vertical", qz), ("lateral", qy)):
                if q is None:
                    continue
                self._need(name, np.any(q))
                if name in planes:
                    f[name] += planes[name].load_matrix[_WIRE[wire]] @ np.asarray(q, float)
        for x, fz, fy in point_loads:
            for name, force in (("vertical", fz), ("lateral", fy)):
                self._need(name, force != 0.0)
                if name in planes:
                    dofs, vals = [0] * 4, [0.0] * 4
                    k = self.stencils[(name, 0)].point_load(x, force, dofs, vals, 0)
                    np.add.at(f[name], dofs[:k], vals[:k])
        return f

    def _need(self, plane: str, nonzero: object) -> None:
        if plane == "lateral" and nonzero and self.model.lateral is None:
            raise ValueError("lateral loads need a model built with planes='both'")

    def solve(self, f: dict[str, np.ndarray]) -> StaticState:
        """Static state under the load vectors f (from `load_vectors`)."""
        u = {name: self.factors[name].solve(fv) for name, fv in f.items()}
        nd = self.mdof.size
        slack, force = np.zeros(nd, dtype=bool), np.zeros(nd)
        extra = np.zeros_like(u["vertical"])
        if self.slack is not None:
            q = self.slack.elastic_force(u["vertical"], np.empty(nd))
            idx, mu = self.slack.active_set(q)
            for j, mj in zip(idx.tolist(), mu.tolist(), strict=True):
                lo, hi, zj = self.slack.window(j)
                u["vertical"][lo:hi] -= mj * zj
                extra[self.mdof[j]] -= mj
                extra[self.cdof[j]] += mj
            slack[idx] = True
            force[:] = self.slack.force
        else:
            v = u["vertical"]
            force[:] = (self.model.design.dropper_force_N
                        + self.model.dropper_stiffness_N_per_m * (v[self.mdof] - v[self.cdof]))
        res = 0.0
        for name, fv in f.items():
            k = self._planes()[name].stiffness
            r = k @ u[name] - fv - (extra if name == "vertical" else 0.0)
            res = max(res, float(np.linalg.norm(r)) / max(float(np.linalg.norm(fv)), 1e-300))
        return StaticState(u, slack, force, res if any(np.any(v) for v in f.values()) else 0.0,
                           self.model.static_residual)

    def contact_height(self, state: StaticState, x: float) -> float:
        """Contact-wire height [m] at x in a static state."""
        u = np.append(state.u["vertical"], 0.0)
        return self.stencils[("vertical", 0)].evaluate(x, u, None)[0]


def model_static_solver(model: CatenaryModel) -> StaticSolver:
    """The `StaticSolver` of a built model, made once per model (`CatenaryModel.derived`,
    like its stencils): the factorised stiffness and the droppers' solves depend on the
    model alone, and a solve leaves the solver as it was (its slack test starts from all
    droppers taut each time), so the static starts of an ensemble's members or of a sweep
    worker's cases share it."""
    solver: StaticSolver = model.derived(("static solver",), lambda: StaticSolver(model))
    return solver


def static_state(model: CatenaryModel, wire_loads: Mapping[Any, Any] | None = None,
                 point_loads: Sequence[Any] = ()) -> StaticState:
    """Static state of ``model`` under extra loads (see `StaticSolver.load_vectors`)."""
    solver = model_static_solver(model)
    return solver.solve(solver.load_vectors(wire_loads, point_loads))
