"""Time integration of a catenary model, with the per-step API of the co-simulation.

    model = build_model(load_catenary("en50318_2002"), element_size_m=0.5, planes="vertical")
    cat = CatenaryIntegrator(model, dt=2e-4, scheme="newmark", static=static_state(model))
    for each step:
        z, y, zdot, ydot, dzdx, dydx = cat.contact_wire_at(x_contact)   # or read_contact_wire
        cat.set_point_loads([x_contact], [f_up])                        # replaces the last ones
        cat.set_distributed_loads("contact", qz=None, qy=q_lateral)     # optional, [N/m] (n_s,)
        cat.step()

Per-step API (cheap, no array allocation):
    contact_wire_at(x) -> WireKinematics(z, y, dz_dt, dy_dt, dz_dx, dy_dx)
    read_contact_wire(x, out (6,))
    set_point_loads(xs, fz, fy=None, wire="contact"), clear_point_loads()
    set_distributed_loads(wire, qz=None, qy=None)      # consistent nodal loads
    step()
    steady_arm_uplift(out (n_arms,)), dropper_forces(out (n_d,))
    wire_state(wire, y, z, dy_dt, dz_dt)               # node arrays (n_s,) for the wind
Other readouts: time_s, wire_x (n_s,), steady_arm_x (n_arms,), node_positions(wire)
(n_s, 3), dropper_endpoints() (n_d, 2, 3), steady_arm_points() (n_arms, 2, 3),
set_state(plane, u, v), energy(), slack.slack (n_d,) bool, path.

Units: x, y, z [m] absolute (z above rail, y lateral including stagger), forces [N] (z up,
y left), loads per length [N/m]. The state is the displacement about the design state;
`static` (an `equilibrium.StaticState`) sets the start (e.g. under a mean wind load, which
the caller must then keep applying). Slack droppers: see `droppers.SlackDroppers`.

A `CatenaryIntegrator` is an `ensemble.EnsembleIntegrator` of one member: ``path="kernel"``
runs the compiled kernels (`kernels`), ``path="reference"`` today's LAPACK/BLAS code
(`reference.ReferenceIntegrator`), ``"auto"`` the kernels when numba works (environment
variable ``PANCAT_COMPUTE_PATH`` overrides it). A single run and the same member of an
ensemble therefore run the same code.
"""

from __future__ import annotations

from typing import Any

from pancat.catenary.ensemble import EnsembleIntegrator
from pancat.catenary.equilibrium import StaticState
from pancat.catenary.member import KernelMember
from pancat.catenary.model import CatenaryModel
from pancat.catenary.reference import MAX_POINT_LOADS, WIRES, WireKinematics

__all__ = ["MAX_POINT_LOADS", "WIRES", "CatenaryIntegrator", "WireKinematics"]

_FAST = ("contact_wire_at", "read_contact_wire", "set_point_loads", "clear_point_loads",
         "set_distributed_loads", "step", "steady_arm_uplift", "dropper_forces", "wire_state")


class CatenaryIntegrator:
    """Newmark / HHT-alpha integrator of a built catenary (see module docstring).

    Args:
        model: the built model.
        dt: time step [s].
        scheme: "newmark" (average acceleration) or "hht".
        hht_alpha: HHT parameter in [-1/3, 0] (used with scheme="hht").
        static: start state (`static_state(model, ...)`); None starts at the design state.
        slack_droppers: droppers go slack (None: as the catenary file says).
        flush_interval: steps between flushes of subnormal floats.
        path: "auto", "kernel" or "reference" (see module docstring); ``.path`` says
            which runs.
    """

    def __init__(self, model: CatenaryModel, dt: float, scheme: str = "newmark",
                 hht_alpha: float = -0.05, static: StaticState | None = None,
                 slack_droppers: bool | None = None, flush_interval: int = 100,
                 path: str = "auto") -> None:
        self.ensemble = EnsembleIntegrator(model, dt, [static], scheme, hht_alpha,
                                           slack_droppers, flush_interval, path)
        self.path = self.ensemble.path
        impl = (self.ensemble.member(0) if self.path == "reference"
                else KernelMember(self.ensemble))
        self._impl = impl
        for name in _FAST:  # bound methods: no attribute forwarding per step
            setattr(self, name, getattr(impl, name))

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name == "_impl":
            raise AttributeError(name)
        return getattr(self._impl, name)
