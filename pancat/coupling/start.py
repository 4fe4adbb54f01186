"""The start of a coupled run: both subsystems in static equilibrium in contact.

A pantograph's static force F0 is its force at the nominal working height: where its
strip presses the wire at the wire's *design* height (EN 50318: "the lower spring
referenced to the nominal wire height, so the start position does not bias Fm"). Under
the pantograph the static wire is higher than that (3.8 mm at x = 1 m on EN 50318, a few
cm mid-span), and there the pantograph pushes F = F0 + dF/dh (h - h_nominal), its static
characteristic's slope dF/dh (< 0) taken from its linearisation (`static_slope`).

`static_start` therefore (1) assembles each pantograph at its nominal height with F0
(`assemble`: spring rest lengths recomputed, Pombo et al. 2009 Sec. 3.4) for the slope,
(2) solves the fixed point of the catenary's static state under its mean loads (stagger
pull-off is in the design state; a mean wind load from the hooks) plus the pantographs'
forces F (+ mean aerodynamic uplift) and F(h) at the resulting strip heights (wire height
+ the contact law's static penetration), (3) assembles each pantograph at that height with
that F. The first step starts at rest, and the pantograph's force-height characteristic
is that of the nominal assembly (exactly for the two-mass model, whose characteristic is
affine; to first order for linkages).

With ``raising=True`` (the paper's raising transient) the catenary starts unloaded by the
pantographs, and each pantograph, assembled at its nominal height, is placed
`RAISING_GAP_M` below the wire at rest: the uplift it is built for raises it.

Base height: the train-frame origin of a pantograph sits `base_height_m` above the rail.
`default_base_height` places it so that at the wire's design height the strip works at
the model's reference height (`Pantograph.working_height_m` after `load_pantograph`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import mujoco
import numpy as np

from pancat.catenary import StaticSolver, StaticState
from pancat.catenary.assembly import CONTACT
from pancat.catenary.equilibrium import model_static_solver
from pancat.catenary.loads import model_stencil
from pancat.coupling.contact_geometry import strip_contact_point
from pancat.coupling.cosim import CoupledPantograph
from pancat.coupling.ensemble_loop import law_parameters
from pancat.errors import InputError
from pancat.kernels import contact as ck
from pancat.kernels import kernel_path
from pancat.log import get_logger

if TYPE_CHECKING:
    from pancat.catenary.model import CatenaryModel
    from pancat.coupling.contact import ContactLaw
    from pancat.pantograph import Pantograph

RAISING_GAP_M = 0.05
"""Gap below the static wire at which a raising transient starts [m] (chosen: a few
centimetres, so the strip reaches the wire within a fraction of a second)."""

SETTLE_DURATION_S = 2.0
"""Settling time of the start against the static wire [s] (strip roll of the CX: 3.6 Hz,
damped by the settling contact damping within a few tenths of a second)."""
SETTLE_TOLERANCE = 0.02
"""Relative difference of the settled from the expected contact force above which the
settling is discarded [-]."""
SETTLE_DAMPING_NS_PER_M = 4000.0
"""Contact damping while settling [N s/m] (near-critical for a 10 kg head on 1e5 N/m)."""

_BISECTION_STEPS = 80
_EQUILIBRIUM_ITERS = 20  # fixed point converges by |dF/dh| x wire compliance ~ 0.05 per pass
_MAX_PENETRATION_M = 1.0


def static_penetration(law: ContactLaw, force_N: float) -> float:
    """Penetration [m] at which `law` gives `force_N` [N] at zero rate (bisection)."""
    lo, hi = 0.0, _MAX_PENETRATION_M
    if law.force(hi, 0.0) < force_N:
        raise ValueError(f"contact law cannot carry {force_N} N within {hi} m")
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        if law.force(mid, 0.0) < force_N:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def strip_centre(panto: Pantograph) -> tuple[float, float, float]:
    """Midpoint of the strip's P-Q in the train frame [m] at the current state."""
    p, q = panto.contact_segment()
    x, y, z = (0.5 * (float(a) + float(b)) for a, b in zip(p, q, strict=True))
    return x, y, z


def default_base_height(panto: Pantograph, model: CatenaryModel, x_m: float, law: ContactLaw,
                        static_force_N: float) -> float:
    """Base height [m] putting the strip at its reference height at the design wire height.

    Args:
        panto: a freshly loaded pantograph (assembled at its reference height).
        model: the catenary model; x_m: strip x [m]; law: contact law;
        static_force_N: static contact force [N].
    """
    z_design = float(model.geometry.contact_design_z(np.array([x_m]))[0])
    base: float = z_design + static_penetration(law, static_force_N) - panto.working_height_m
    return base


_log = get_logger(__name__)


@dataclass
class StaticStart:
    """The static state a run starts from.

    Attributes:
        state: catenary static state (`pancat.catenary.StaticState`).
        strip_x_m: strip x of each pantograph at t = 0 [m].
        wire_z_m: static contact-wire height at each strip [m].
        penetration_m: static penetration of each pantograph [m].
        force_N: static force of each pantograph at its start height [N] (the wire also
            carries any mean aerodynamic uplift).
        nominal_height_m: strip height above the base at which each pantograph gives its
            nominal static force, at the wire's design height [m].
    """

    state: StaticState
    strip_x_m: list[float]
    wire_z_m: list[float]
    penetration_m: list[float]
    force_N: list[float]
    nominal_height_m: list[float]


def static_slope(panto: Pantograph) -> float:
    """dF/dh of the assembled pantograph's static contact force [N/m] (negative).

    From its linearisation about the static state (`pancat.pantograph.dynamics`): the
    strip's static receptance H(0) [m/N] gives dF/dh = -1 / H(0) (two-mass model:
    -1 / (1/k1 + 1/k2)).
    """
    from pancat.pantograph.dynamics import linearise, receptance

    h0 = float(np.real(receptance(linearise(panto), [0.0])[0]))
    return -1.0 / h0


def strip_can_rotate(panto: Pantograph) -> bool:
    """Whether the mechanism has a joint other than a slide joint (a hinge, ball or free
    joint: the strip can pitch or roll, e.g. the CX linkage); a lumped-mass model of slide
    joints only (the EN 50318 reference pantographs) cannot."""
    slide = int(mujoco.mjtJoint.mjJNT_SLIDE)
    return any(int(t) != slide for t in panto.model.jnt_type)


def settle_in_contact(panto: Pantograph, law: ContactLaw, wire_y_m: float, wire_z_m: float,
                      force_N: float,
                      uplift_N: float = 0.0, duration_s: float = SETTLE_DURATION_S,
                      path: str = "auto") -> bool:
    """Let the assembled pantograph settle against a fixed, level wire, at rest at the end.

    A mechanism of slide joints only (`strip_can_rotate` False) is not stepped: an
    off-centre contact exerts no moment it could respond to, and its assembly already
    balances the force, so stepping it would end where it started (measured on the EN 50318
    reference pantograph: 2e-16 m in qpos, 4e-12 N on σ of the run; a test keeps this
    true); its velocities are zeroed as after a settling, and True is returned.

    `assemble` balances a static force at the strip's centre; the wire (stagger) touches
    the strip off-centre, so a linkage whose strip can roll (CX) would start with an
    unbalanced moment and ring. The mechanism is stepped in its train frame against the
    wire at lateral position `wire_y_m` and height `wire_z_m` [m] (train frame) with the
    run's contact law plus `SETTLE_DAMPING_NS_PER_M` of contact damping; its velocities
    are then zeroed. Springs are not changed. If the settled force is not within
    `SETTLE_TOLERANCE` of `force_N` [N] (e.g. a contact too stiff for the step), the
    assembled state is restored. A mean aerodynamic uplift `uplift_N` [N] acts meanwhile
    as a vertical force at the strip's centre of mass (the run's hooks apply the real
    wrenches from the first step).

    The contact of each step is compiled (`pancat.kernels.contact.settle_contact`, the
    same formulas in the same order: the same settled state) unless `path` (as
    `pancat.kernels.kernel_path`) is "reference" or the kernel does not compile.

    Returns:
        Whether the settled state was kept.
    """
    m, d = panto.model, panto.data
    if not strip_can_rotate(panto):
        d.qvel[:] = 0.0
        panto.clear_contact_force()
        mujoco.mj_forward(m, d)
        return True
    saved, ext = d.qpos.copy(), panto.ext_wrench.copy()
    panto.ext_wrench[panto.strip_id, 2] += uplift_N
    panto.sync_wrenches()
    n_steps = int(round(duration_s / panto.timestep))
    pen = _settle_compiled(panto, law, wire_y_m, wire_z_m, n_steps, path)
    if pen is None:
        pen = _settle_python(panto, law, wire_y_m, wire_z_m, n_steps)
    settled = law.force(pen, 0.0)
    kept: bool = abs(settled - force_N) <= SETTLE_TOLERANCE * force_N
    if not kept:
        _log.warning("static start: the settling in contact was discarded (settled force "
                     "%.1f N, expected %.1f N, beyond %.0f %%): the run starts from the "
                     "assembled pose", settled, force_N, 100 * SETTLE_TOLERANCE)
        d.qpos[:] = saved
    d.qvel[:] = 0.0
    panto.ext_wrench[:] = ext
    panto.sync_wrenches()
    panto.clear_contact_force()
    mujoco.mj_forward(m, d)
    return kept


def _settle_python(panto: Pantograph, law: ContactLaw, wire_y_m: float, wire_z_m: float,
                   n_steps: int) -> float:
    """The settling steps with the contact in Python; returns the last penetration [m]."""
    pen = 0.0
    for _ in range(n_steps):
        panto.step1()
        p, q = panto.strip_P.tolist(), panto.strip_Q.tolist()
        vp, vq = (v.tolist() for v in panto.contact_segment_velocity())
        c = strip_contact_point(p, q, vp, vq, 0.5 * (p[0] + q[0]), wire_y_m, wire_z_m)
        force = law.force(c.penetration_m, 0.0)
        if force > 0.0:
            force = max(force + SETTLE_DAMPING_NS_PER_M * c.penetration_rate_m_per_s, 0.0)
        nx, ny, nz = c.normal
        panto.apply_contact_force(-force * nx, -force * ny, -force * nz, *c.point)
        panto.step2()
        pen = c.penetration_m
    return pen


def _settle_compiled(panto: Pantograph, law: ContactLaw, wire_y_m: float, wire_z_m: float,
                     n_steps: int, path: str) -> float | None:
    """The settling steps with the compiled contact (`ck.settle_contact`); the last
    penetration [m], or None (reference path or no numba: nothing was stepped)."""
    kernel = ck.settle_contact
    if kernel_path(path) != "kernel" or not hasattr(kernel, "py_func"):
        return None
    ids, ptr, arrays = ck.pantograph_tables(panto)
    ids_a, ptr_a = np.array(ids, np.int64), np.array(ptr, np.int64)
    row = law_parameters(law)
    res = np.empty(10)
    args = (ptr_a, ids_a, float(wire_y_m), float(wire_z_m), int(row[0]), *row[1:],
            SETTLE_DAMPING_NS_PER_M, res)
    m, d = panto.model, panto.data
    step1, step2 = mujoco.mj_step1, mujoco.mj_step2
    fn: Any = kernel
    pen = 0.0
    for i in range(n_steps):
        step1(m, d)
        if i == 0:  # compiled (or loaded) here; a kernel that fails runs in Python
            fn, pen = ck.compiled_or_python(kernel, *args,
                                            then="the settling runs its Python form")
        else:
            pen = fn(*args)
        step2(m, d)
    del arrays  # kept alive until here
    return float(pen)


def _assemble(cp: CoupledPantograph, height: float, force: float, k: int, x: float,
              source: str | None) -> None:
    try:
        cast(Any, cp.panto).assemble(height, force)  # a Pantograph (typed loosely there)
    except InputError as exc:
        raise InputError(source, f"pantographs.{k}", f"cannot reach the wire at "
                         f"x = {x:.2f} m: {exc.reason}") from None


def static_start(model: CatenaryModel, pantographs: list[CoupledPantograph], law: ContactLaw,
                 start_x_m: float, wire_loads: dict[str, Any] | None = None,
                 raising: bool = False, source: str | None = None,
                 uplift_N: list[float] | None = None) -> StaticStart:
    """Static catenary state and pantographs assembled in contact (see module docstring).

    Args:
        model: the catenary model.
        pantographs: leading first, with `offset_m`, `base_height_m`, `static_force_N`.
        law: contact law.
        start_x_m: base x of the leading pantograph at t = 0 [m].
        wire_loads: mean loads per length {"contact"|"messenger": (qz, qy)} [N/m] or None.
        raising: the raising transient instead of a start in contact.
        source: scenario file for error messages.
        uplift_N: mean aerodynamic uplift of each pantograph [N] or None: the wire carries
            the pantograph's force + uplift, the springs are assembled for its force alone.

    Raises:
        InputError: a pantograph cannot reach the static wire (working height out of range).
    """
    solver = model_static_solver(model)
    extra = uplift_N or [0.0] * len(pantographs)

    def strip_xs() -> list[float]:
        return [start_x_m - cp.offset_m + strip_centre(cp.panto)[0] for cp in pantographs]

    xs = strip_xs()
    for attempt in range(2):  # the strip's x may move with the assembly height (linkages)
        nominal, slopes = [], []
        for k, (x, cp) in enumerate(zip(xs, pantographs, strict=True)):
            z_design = float(model.geometry.contact_design_z(np.array([x]))[0])
            nominal.append(z_design + static_penetration(law, cp.static_force_N + extra[k])
                           - cp.base_height_m)
            _assemble(cp, nominal[k], cp.static_force_N, k, x, source)
            slopes.append(static_slope(cp.panto))
        state, zs, heights, forces = _equilibrium(solver, law, pantographs, xs, extra,
                                                  nominal, slopes, raising, wire_loads)
        for k, (x, cp) in enumerate(zip(xs, pantographs, strict=True)):
            if raising:  # springs as at the nominal height, released below the wire
                cast(Any, cp.panto).place_at_height(heights[k])
            else:
                _assemble(cp, heights[k], forces[k], k, x, source)
        new = strip_xs()
        if attempt == 1 or max(abs(a - b) for a, b in zip(new, xs, strict=True)) < 1e-9:
            break
        xs = new
    if not raising:  # settled once, in the last pass's equilibrium (a settling is 2000 steps)
        for k, (x, cp) in enumerate(zip(xs, pantographs, strict=True)):
            y_w = static_wire_y(solver, state, x)
            settle_in_contact(cp.panto, law, y_w - cp.base_lateral_m,
                              zs[k] - cp.base_height_m, forces[k] + extra[k], extra[k])
        if attempt == 1:  # the strip's x after the settling (its roll moves it slightly)
            xs = strip_xs()
    pens = [-RAISING_GAP_M if raising else static_penetration(law, f + s)
            for f, s in zip(forces, extra, strict=True)]
    return StaticStart(state, xs, zs, pens, forces, nominal)


def static_wire_y(solver: StaticSolver, state: StaticState, x: float) -> float:
    """Lateral position of the contact wire [m] at x in a static state (with stagger; the
    design shape when the lateral plane is not simulated)."""
    if "lateral" in state.u:
        u = np.append(state.u["lateral"], 0.0)
        return solver.stencils[("lateral", 0)].evaluate(x, u, None)[0]
    return design_wire_y(solver.model, x)


def design_wire_y(model: CatenaryModel, x: float) -> float:
    """Lateral position of the contact wire [m] at x [m] in the design state (stagger)."""
    return model_stencil(model, "lateral_design", CONTACT).evaluate(x, None, None)[0]


def _equilibrium(solver: StaticSolver, law: ContactLaw, pantographs: list[CoupledPantograph],
                 xs: list[float], extra: list[float], nominal: list[float],
                 slopes: list[float], raising: bool, wire_loads: dict[str, Any] | None
                 ) -> tuple[StaticState, list[float], list[float], list[float]]:
    """Fixed point of wire height and pantograph force F = F0 + dF/dh (h - h_nominal).

    Returns (static state, wire heights [m], strip heights above the base [m], forces [N]).
    """
    forces = [cp.static_force_N for cp in pantographs]
    for _ in range(_EQUILIBRIUM_ITERS):
        loads = [] if raising else [(x, f + s, 0.0) for x, f, s in zip(xs, forces, extra,
                                                                        strict=True)]
        state = solver.solve(solver.load_vectors(wire_loads, loads))
        zs = [solver.contact_height(state, x) for x in xs]
        heights = [z + (-RAISING_GAP_M if raising else static_penetration(law, f + s))
                   - cp.base_height_m
                   for z, f, s, cp in zip(zs, forces, extra, pantographs, strict=True)]
        new = [cp.static_force_N + g * (h - h0) for cp, g, h, h0
               in zip(pantographs, slopes, heights, nominal, strict=True)]
        if raising or max(abs(a - b) for a, b in zip(new, forces, strict=True)) < 1e-9:
            break
        forces = new
    return state, zs, heights, forces
