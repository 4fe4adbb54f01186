"""The built line: a catenary with its imperfections and climate, solved statically.

    model = build_line_model(spec, 0.5, "vertical", imperfections, climate, source)

A built line is not the designed one. Its droppers were cut to the design lengths with a
scatter, clamped with a position scatter, hung from supports and steady arms whose heights
scatter, and the contact wire carries a profile deviation; ice, wear and temperature then
change the loads and (for a fixed termination) the tensions. What stays from the build
is each dropper's *rest length* and the anchors of the supports. The line's static state
is therefore solved, not prescribed:

1. the current conditions (`conditions`): ice adds mass rho pi t (d + t) per length to
   both wires and widens their drag diameter to d + 2 t; wear scales the contact wire's
   mass by the remaining fraction r and its EI by r^2 (uniform, or per element from a
   wear file; the worn flat raises the contact surface: a surface offset); a
   fixed-termination wire gets the tension of its length compatibility (step 5);
2. the form-finding of `statics` on the (position-scattered) geometry under the current
   conditions: the design state whose matrices the model keeps (dropper stiffness,
   lateral pendulums and dropper masses from it);
3. the profile's long part (wavelengths above the mean dropper spacing) is built in: the
   form-finding again, targeting design height + long part at every dropper and support;
4. the rest-length errors delta of the droppers: the scatter, plus, when the conditions or
   positions differ from the reference build (design positions, reference climate,
   unworn wire), the reference line's rest length minus the current one (rest length =
   length - tension / stiffness); with the support anchor offsets they are loads on the
   assembled line (+k delta on the messenger, -k delta on the contact wire at each
   dropper; k_s e at a messenger support, k_arm e at a steady arm), solved on the model's
   own stiffness: the built state, which becomes the reference state and preloads of the
   model (it is in equilibrium there: `CatenaryModel.static_residual`);
5. for a wire with ``termination = "fixed"``: its tension T solves the length
   compatibility S(T) = S0 (1 + alpha dtheta)(1 + T / EA), S the wire's length in the
   built state (L + 1/2 int w'^2 dx, exact for the Hermite field through the geometric
   stiffness with T = 1), S0 its unstretched length at the reference temperature.

A built line without a static solution (a dropper in compression or of non-positive
length, the contact wire touching the messenger) raises `ModelError` with the reason.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from pancat.catenary import assembly as asm
from pancat.catenary import statics
from pancat.catenary.geometry import build_geometry
from pancat.catenary.imperfections import ClimateSection, ImperfectionSection
from pancat.catenary.model import (
    CatenaryModel,
    build_model,
    build_model_from,
    vertical_wire_matrices,
)
from pancat.catenary.profile import (
    ContactSurfaceOffset,
    read_profile_csv,
    resample,
    split_profile,
    synthesise_profile,
)
from pancat.catenary.spec import CatenarySpec
from pancat.errors import InputError, ModelError

if TYPE_CHECKING:
    from pancat.catenary.geometry import CatenaryGeometry
    from pancat.config import Scenario

WIRES = ("contact", "messenger")
_ITEMS = ("dropper_length", "dropper_position", "support_height", "steady_arm_height")
_PROFILE_STREAM = len(_ITEMS)
_TENSION_TOL = 1e-9  # relative change of a fixed wire's tension at convergence [-]
_TENSION_ITER = 40


@dataclass(frozen=True)
class LineRealisation:
    """One seeded realisation of a line's imperfections (all [m]).

    Attributes:
        dropper_length_m: rest-length error of each dropper (+ = longer), shape (n_d,).
        dropper_position_m: clamp position error along x, shape (n_d,).
        support_height_m: messenger support anchor height error, shape (n_spans + 1,).
        steady_arm_height_m: steady-arm anchor height error, shape (n_spans + 1,).
        profile_x_m, profile_m: the profile deviation on a uniform grid, (m,) each, or
            None; profile_long_m / profile_short_m its split at the dropper spacing.
        cutoff_wavelength_m: the split wavelength (mean dropper spacing) [m].
        wear_fraction: remaining contact-wire section [-] (1 = unworn).
    """

    dropper_length_m: np.ndarray
    dropper_position_m: np.ndarray
    support_height_m: np.ndarray
    steady_arm_height_m: np.ndarray
    profile_x_m: np.ndarray | None = None
    profile_m: np.ndarray | None = None
    profile_long_m: np.ndarray | None = None
    profile_short_m: np.ndarray | None = None
    cutoff_wavelength_m: float = math.inf
    wear_fraction: float = 1.0
    wear_x_m: np.ndarray | None = None
    wear_profile: np.ndarray | None = None

    def section_fraction_at(self, x: np.ndarray) -> np.ndarray:
        """Remaining contact-wire section at x [m] (1 outside a wear file's range) [-]."""
        if self.wear_profile is None:
            return np.full(np.shape(x), self.wear_fraction)
        wear_x = cast(np.ndarray, self.wear_x_m)  # set together with wear_profile
        r: np.ndarray = np.interp(x, wear_x, self.wear_profile, left=1.0, right=1.0)
        return r

    @property
    def worn(self) -> bool:
        return self.wear_profile is not None or self.wear_fraction != 1.0


@dataclass
class BuiltLine:
    """What `build_line_model` built in (kept on the model as `CatenaryModel.line`)."""

    realisation: LineRealisation | None
    climate: ClimateSection | None
    tension_N: dict[str, float] = field(default_factory=dict)
    rest_length_error_m: np.ndarray | None = None
    wear_flat_m: float = 0.0
    tension_iterations: int = 0


def standard_truncated_draws(seed: int, stream: int, n: int, bound: float) -> np.ndarray:
    """n standard normal draws truncated at +-bound [-], from the generator (seed, stream).

    The same (seed, stream) gives the same draws at every standard deviation, so a scatter
    level only scales them.
    """
    from scipy.stats import truncnorm

    rng = np.random.default_rng([seed, stream])
    draws: np.ndarray = truncnorm.rvs(-bound, bound, size=n, random_state=rng)
    return draws


def mean_dropper_spacing(spec: CatenarySpec) -> float:
    """Mean distance between successive droppers of a span [m] (the span if < 2)."""
    pos = spec.geometry.dropper_positions_m
    return float(np.mean(np.diff(pos))) if len(pos) >= 2 else spec.spans.length_m


def check_imperfections(imp: ImperfectionSection, spec: CatenarySpec, source: str | None,
                        path: str = "imperfections") -> None:
    """Scatter sizes against the line: raises InputError for an absurd one."""
    g, b = spec.geometry, imp.truncation_sd
    shortest = g.encumbrance_m - g.presag_m
    if imp.dropper_length_sd_m * b >= shortest:
        raise InputError(source, f"{path}.dropper_length_sd_m",
                         f"{imp.dropper_length_sd_m} m x {b} sd reaches the shortest design "
                         f"dropper length ({shortest:g} m): absurd")
    pos = np.concatenate([[0.0], g.dropper_positions_m, [spec.spans.length_m]])
    half_gap = 0.5 * float(np.min(np.diff(pos)))
    if g.dropper_positions_m and imp.dropper_position_sd_m * b >= half_gap:
        raise InputError(source, f"{path}.dropper_position_sd_m",
                         f"{imp.dropper_position_sd_m} m x {b} sd reaches half the smallest "
                         f"dropper gap ({half_gap:g} m): droppers could cross")
    for name in ("support_height_sd_m", "steady_arm_height_sd_m"):
        if getattr(imp, name) * b >= 0.5 * g.encumbrance_m:
            raise InputError(source, f"{path}.{name}", f"{getattr(imp, name)} m x {b} sd "
                             f"reaches half the encumbrance ({g.encumbrance_m:g} m): absurd")


def realise(imp: ImperfectionSection, spec: CatenarySpec, source: str | None = None
            ) -> LineRealisation:
    """Draw the realisation of `imp` on the line `spec` (seeded; see module docstring).

    Raises:
        InputError: an absurd scatter, a bad profile file.
    """
    check_imperfections(imp, spec, source)
    n_sp, b = spec.spans.count, imp.truncation_sd
    n_d = n_sp * len(spec.geometry.dropper_positions_m)
    sizes = {"dropper_length": n_d, "dropper_position": n_d, "support_height": n_sp + 1,
             "steady_arm_height": n_sp + 1}
    vals = {}
    for k, item in enumerate(_ITEMS):
        sd = getattr(imp, f"{item}_sd_m")
        sign = -1.0 if imp.antithetic else 1.0
        vals[item] = (sign * sd * standard_truncated_draws(imp.seed, k, sizes[item], b)
                      if sd > 0.0 else np.zeros(sizes[item]))
    if spec.supports.line_ends == "pinned":
        vals["support_height"][[0, -1]] = 0.0  # anchored ends: no height scatter
    prof = imp.profile
    cutoff = mean_dropper_spacing(spec)
    px = pd = pl = ps = None
    length = spec.spans.count * spec.spans.length_m
    if prof.file is not None:
        x, d = read_profile_csv(_resolve(prof.file, source), length, prof.max_gap_m)
        px, pd = resample(x, d, length, prof.grid_step_m)
    elif not prof.is_zero:
        rng = np.random.default_rng([imp.seed, _PROFILE_STREAM])
        px, pd = synthesise_profile(prof, length, rng, spec.spans.length_m, cutoff)
    if px is not None:
        pl, ps = split_profile(cast(np.ndarray, pd), prof.grid_step_m, cutoff)  # set with px
    wx = wr = None
    if imp.wear.file is not None:
        wx, wr = read_profile_csv(_resolve(imp.wear.file, source), length, imp.wear.max_gap_m,
                                  "imperfections.wear.file",
                                  "position_m, remaining_section_fraction", _fraction_check)
    return LineRealisation(vals["dropper_length"], vals["dropper_position"],
                           vals["support_height"], vals["steady_arm_height"], px, pd, pl, ps,
                           cutoff, imp.wear.remaining_section_fraction, wx, wr)


def _fraction_check(r: float) -> str | None:
    if r > 1.0:
        return f"remaining section fraction {r} is above 1 (1 = unworn)"
    if r < 0.5:
        return (f"remaining section fraction {r} removes more than the wire can lose "
                "(at most half the section)")
    return None


def _resolve(path: str, source: str | None) -> Path:
    p = Path(path)
    if not p.is_absolute() and source and not p.is_file():
        candidate = Path(source).parent / p
        if candidate.is_file():
            return candidate
    return p


def wear_flat_height(diameter_m: float, remaining_fraction: float) -> float:
    """Height [m] of the flat worn into a round wire of diameter d leaving fraction r.

    The lost area is the circular segment of height h: R^2 acos((R-h)/R) - (R-h)
    sqrt(2 R h - h^2) = (1 - r) pi R^2, solved for h (bisection, h <= R for r >= 1/2).
    """
    r_w = 0.5 * diameter_m
    lost = (1.0 - remaining_fraction) * math.pi * r_w**2
    lo, hi = 0.0, r_w
    for _ in range(80):
        h = 0.5 * (lo + hi)
        seg = r_w**2 * math.acos((r_w - h) / r_w) - (r_w - h) * math.sqrt(2 * r_w * h - h * h)
        lo, hi = (h, hi) if seg < lost else (lo, h)
    return 0.5 * (lo + hi)


def conditions(spec: CatenarySpec, climate: ClimateSection | None, wear_fraction: float,
               tension_N: dict[str, float] | None = None) -> CatenarySpec:
    """The catenary under ice, wear and the given wire tensions (see module docstring)."""
    wires = {}
    for w in WIRES:
        wire = getattr(spec, f"{w}_wire")
        m, ei, d = wire.mass_per_length_kg_per_m, wire.bending_stiffness_N_m2, wire.diameter_m
        ei_lat = wire.lateral_bending_stiffness_N_m2
        if w == "contact" and wear_fraction != 1.0:
            m, ei, ei_lat = m * wear_fraction, ei * wear_fraction**2, ei_lat * wear_fraction**2
        t = 0.0 if climate is None else climate.ice_thickness_mm * 1e-3
        if t > 0.0:
            assert climate is not None  # t > 0 only with a climate
            m += climate.ice_density_kg_m3 * math.pi * t * (wire.diameter_m + t)
            d = wire.diameter_m + 2.0 * t
        tension = wire.tension_N if tension_N is None else tension_N[w]
        wires[f"{w}_wire"] = dataclasses.replace(
            wire, mass_per_length_kg_per_m=m, bending_stiffness_N_m2=ei,
            lateral_bending_stiffness_N_m2=ei_lat, diameter_m=d, tension_N=tension)
    return dataclasses.replace(spec, **wires)


def _fixed_wires(spec: CatenarySpec) -> list[str]:
    return [w for w in WIRES if getattr(spec, f"{w}_wire").termination == "fixed"]


def climate_changes_line(spec: CatenarySpec, climate: ClimateSection | None) -> bool:
    """Whether the climate changes the line (ice, or temperature on a fixed wire)."""
    if climate is None:
        return False
    return climate.ice_thickness_mm > 0.0 or (climate.delta_temperature_K != 0.0
                                               and bool(_fixed_wires(spec)))


def keeps_matrices(spec: CatenarySpec, imp: ImperfectionSection | None,
                   climate: ClimateSection | None) -> bool:
    """Whether a built line has the ideal line's mass and stiffness matrices.

    Scatter of dropper lengths and support/steady-arm heights and the profile deviation
    change only the reference state and preloads; dropper-position scatter (mesh), wear
    (mass, EI), ice (mass) and a fixed-termination temperature (tension) change the
    matrices: such members need their own ensemble group.
    """
    if climate_changes_line(spec, climate):
        return False
    if imp is None:
        return True
    return imp.dropper_position_sd_m == 0.0 and not imp.has_wear


@dataclass(frozen=True)
class MemberState:
    """A built line as a member of an ensemble over the ideal line's matrices.

    For a built line whose matrices equal the ideal line's (`keeps_matrices`): the state
    about the ideal design is the built one when the member starts from `u` (free DOFs of
    the vertical plane), keeps the constant nodal load `f` (= K u) applied, and its
    dropper forces are the ideal line's law plus `dropper_force_offset_N` (= -k delta_eff:
    a slack dropper goes slack at F_ideal + k (u_m - u_c) + offset = 0).

    Attributes:
        u: displacement of the free vertical DOFs [m, rad], shape (n,).
        f: constant nodal load of the vertical plane [N, N m], shape (n,).
        dropper_force_offset_N: shape (n_d,).
    """

    u: np.ndarray
    f: np.ndarray
    dropper_force_offset_N: np.ndarray


def ensemble_member_state(ideal: CatenaryModel, built: CatenaryModel) -> MemberState:
    """`MemberState` of `built` over `ideal` (same matrices; raises ValueError if not)."""
    pi, pb = ideal.vertical, built.vertical
    if pi.n_dof != pb.n_dof or (pi.stiffness != pb.stiffness).nnz or (pi.mass != pb.mass).nnz:
        raise ValueError("the built line does not share the ideal line's matrices")
    u = pb.design_full[pb.full_of_free] - pi.design_full[pi.full_of_free]
    f = pi.stiffness @ u
    mdof, cdof = (pi.free_of_full[asm.full_dof(ideal.geometry.dropper_station, w)]
                  for w in (1, 0))
    k = ideal.dropper_stiffness_N_per_m
    offset = built.design.dropper_force_N - ideal.design.dropper_force_N \
        - k * (u[mdof] - u[cdof])
    return MemberState(u, f, offset)


def scenario_keeps_matrices(scenario: Scenario) -> bool:
    """`keeps_matrices` of a scenario (`pancat.config.Scenario`), for `ensemble_key`.

    False: the member's built line has its own mass/stiffness matrices and must form its
    own ensemble group.
    """
    from pancat.catenary.spec import load_catenary

    spec = load_catenary(scenario.catenary.name, scenario.catenary.spans)
    imp = scenario.imperfections or spec.imperfections
    return keeps_matrices(spec, imp, scenario.climate)


def build_line_model(spec: CatenarySpec, element_size_m: float | None = None,
                     planes: str = "vertical", imperfections: ImperfectionSection | None = None,
                     climate: ClimateSection | None = None, source: str | None = None
                     ) -> CatenaryModel:
    """The built line (see module docstring); the ideal `build_model` when nothing is set.

    Raises:
        InputError: bad imperfection input (before anything is solved).
        ModelError: the built line has no static solution (the reason is in the text).
    """
    imp = imperfections
    if (imp is None or imp.is_zero) and not climate_changes_line(spec, climate):
        return build_model(spec, element_size_m, planes)
    _check_fixed(spec, climate, source)
    real = realise(imp, spec, source) if imp is not None else None
    wear = 1.0 if real is None else real.wear_fraction
    worn = real is not None and real.worn
    h = spec.mesh.element_size_m if element_size_m is None else float(element_size_m)
    shift = None
    if real is not None and np.any(real.dropper_position_m):
        shift = real.dropper_position_m
    need_ref = shift is not None or worn or climate_changes_line(spec, climate)
    ref_rest = None
    ref = None
    if need_ref:  # the reference build: design positions, reference climate, unworn
        ref = build_model_from(spec, h, "vertical", build_geometry(spec, h),
                               _adjuster(spec, real, None, profile_only=True))
        ref_rest = ref.design.dropper_length_m - ref.design.dropper_force_N \
            / ref.dropper_stiffness_N_per_m
    tensions = {w: getattr(spec, f"{w}_wire").tension_N for w in WIRES}
    line = BuiltLine(real, climate, dict(tensions))

    def build(t: dict[str, float]) -> CatenaryModel:
        cur = conditions(spec, climate, wear, t)
        geom = build_geometry(cur, h, shift)
        if real is not None and real.wear_profile is not None:
            x = geom.station_x
            geom = dataclasses.replace(geom, contact_section_fraction=real.section_fraction_at(
                0.5 * (x[1:] + x[:-1])))
        adj = _adjuster(cur, real, ref_rest, profile_only=False, record=line)
        return build_model_from(cur, h, planes, geom, adj)

    fixed = _fixed_wires(spec) if climate_changes_line(spec, climate) or worn else []
    if fixed:
        # fixed wires only where the line changes (climate, wear): ref is built then
        model = _fixed_tensions(spec, climate, cast(CatenaryModel, ref), tensions, fixed, build,
                                line)
    else:
        model = build(tensions)
    line.tension_N = {w: getattr(model.spec, f"{w}_wire").tension_N for w in WIRES}
    line.wear_flat_m = wear_flat_height(spec.contact_wire.diameter_m, wear) if wear != 1.0 \
        else 0.0
    model.line = line
    model.surface_offset = _surface_offset(real, line.wear_flat_m, model.geometry.length_m,
                                           spec.contact_wire.diameter_m)
    return model


def _check_fixed(spec: CatenarySpec, climate: ClimateSection | None,
                 source: str | None) -> None:
    if climate is None or not climate_changes_line(spec, climate):
        return
    for w in _fixed_wires(spec):
        wire = getattr(spec, f"{w}_wire")
        if wire.axial_rigidity_N is None or wire.thermal_expansion_per_K is None:
            raise InputError(source, f"{w}_wire.termination", "a fixed termination needs "
                             "axial_rigidity_N and thermal_expansion_per_K in the catenary file")


WEAR_GRID_M = 0.05
"""Grid of the contact-surface offset of a wear file without a profile [m]."""


def _surface_offset(real: LineRealisation | None, flat_m: float, length_m: float,
                    diameter_m: float) -> ContactSurfaceOffset | None:
    short = None if real is None or real.profile_short_m is None else real.profile_short_m
    along = real is not None and real.wear_profile is not None
    if short is None and flat_m == 0.0 and not along:
        return None
    if short is None and not along:
        return ContactSurfaceOffset(0.0, length_m, np.full((1, 2), flat_m))
    if short is not None:
        assert real is not None  # short comes from real
        x = cast(np.ndarray, real.profile_x_m)  # set with profile_short_m
        dz = short + flat_m
    else:
        x = WEAR_GRID_M * np.arange(int(math.ceil(length_m / WEAR_GRID_M)) + 1)
        dz = np.full(x.size, flat_m)
    if along:
        table_r = np.linspace(0.5, 1.0, 201)
        table_h = np.array([wear_flat_height(diameter_m, r) for r in table_r])
        assert real is not None  # along only with a realisation
        dz = dz + np.interp(real.section_fraction_at(x), table_r, table_h)
    return ContactSurfaceOffset(0.0, float(x[1] - x[0]), dz[None, :])


def wire_length(model: CatenaryModel, wire: str) -> float:
    """Length of a wire in the model's reference state [m]: L + 1/2 int w'^2 dx."""
    x = model.geometry.station_x
    g, _ = asm.wire_matrices(x, 1.0, 0.0, 0.0)
    q = getattr(model.design, wire)
    return float(x[-1] - x[0] + 0.5 * q @ (g @ q))


def _fixed_tensions(spec: CatenarySpec, climate: ClimateSection | None, ref: CatenaryModel,
                    tensions: dict[str, float], fixed: Sequence[str],
                    build: Callable[[dict[str, float]], CatenaryModel],
                    line: BuiltLine) -> CatenaryModel:
    """Tensions of the fixed wires from their length compatibility (secant per wire)."""
    dtheta = 0.0 if climate is None else climate.delta_temperature_K
    s0 = {}
    for w in fixed:
        wire = getattr(spec, f"{w}_wire")
        s0[w] = wire_length(ref, w) / (1.0 + wire.tension_N / wire.axial_rigidity_N)

    def mismatch(model: CatenaryModel) -> dict[str, float]:
        out: dict[str, float] = {}
        for w in fixed:
            wire = getattr(spec, f"{w}_wire")
            t = getattr(model.spec, f"{w}_wire").tension_N
            target = s0[w] * (1.0 + wire.thermal_expansion_per_K * dtheta) \
                * (1.0 + t / wire.axial_rigidity_N)
            out[w] = wire_length(model, w) - target
        return out

    t_prev = dict(tensions)
    model = build(t_prev)
    g_prev = mismatch(model)
    t_cur = {w: t_prev[w] * (1.02 if g_prev[w] > 0 else 0.98) if w in fixed else t_prev[w]
             for w in WIRES}
    for it in range(1, _TENSION_ITER + 1):
        model = build(t_cur)
        g_cur = mismatch(model)
        done = True
        t_next = dict(t_cur)
        for w in fixed:
            dg = g_cur[w] - g_prev[w]
            step = 0.0 if dg == 0.0 else -g_cur[w] * (t_cur[w] - t_prev[w]) / dg
            t_next[w] = max(t_cur[w] + step, 0.05 * t_cur[w])
            done &= abs(step) <= _TENSION_TOL * t_cur[w]
        line.tension_iterations = it
        if done:
            return model
        t_prev, g_prev, t_cur = t_cur, g_cur, t_next
    raise ModelError(f"built line: fixed-termination tensions did not converge in "
                     f"{_TENSION_ITER} iterations")


def _adjuster(spec: CatenarySpec, real: LineRealisation | None, ref_rest: np.ndarray | None,
              profile_only: bool, record: BuiltLine | None = None
              ) -> Callable[..., statics.VerticalDesign]:
    """The `build_model_from` adjustment that solves the built state (module docstring)."""

    def adjust(geom: CatenaryGeometry, design: statics.VerticalDesign, k_full: sp.spmatrix,
               k_d: np.ndarray, arm_support: np.ndarray, constrained: np.ndarray
               ) -> statics.VerticalDesign:
        target = design
        if real is not None and real.profile_long_m is not None:
            px, pl = cast(np.ndarray, real.profile_x_m), real.profile_long_m  # set together

            def zl(x: np.ndarray) -> np.ndarray:
                z: np.ndarray = np.interp(x, px, pl)
                return z

            geom_t = dataclasses.replace(
                geom, contact_dropper_z=geom.contact_dropper_z + zl(geom.dropper_x),
                contact_support_z=geom.contact_support_z + zl(geom.support_x))
            lw, (kc, _), (km, _) = vertical_wire_matrices(spec, geom.station_x)
            target = statics.form_find_vertical(
                spec, geom_t, {"contact": (kc, lw), "messenger": (km, lw)}, arm_support)
        if profile_only:
            return target
        n_d, n_sup = geom.dropper_x.size, geom.support_x.size
        delta = np.zeros(n_d) if real is None else real.dropper_length_m.copy()
        if ref_rest is not None:
            delta += ref_rest - (target.dropper_length_m - target.dropper_force_N / k_d)
        e_sup = np.zeros(n_sup) if real is None else real.support_height_m
        e_arm = np.zeros(n_sup) if real is None else real.steady_arm_height_m
        if record is not None:
            record.rest_length_error_m = delta
        return solve_built(spec, geom, target, k_full, k_d, arm_support, constrained, delta,
                           e_sup, e_arm)

    return adjust


def solve_built(spec: CatenarySpec, geom: CatenaryGeometry, target: statics.VerticalDesign,
                k_full: sp.spmatrix,
                k_d: np.ndarray, arm_support: np.ndarray, constrained: np.ndarray,
                delta: np.ndarray, e_sup: np.ndarray, e_arm: np.ndarray
                ) -> statics.VerticalDesign:
    """The built state about `target` for dropper rest-length errors and anchor offsets.

    Args:
        target: a form-found state of the line (the reference the errors are measured from).
        k_full: vertical stiffness, all DOFs (4-DOF layout) [N/m].
        delta: rest-length error of each dropper [m], (n_d,); e_sup, e_arm: anchor height
            errors of the messenger supports and steady arms [m], (n_spans + 1,).

    Raises:
        ModelError: no static solution (dropper in compression or of non-positive length,
            the contact wire touching the messenger).
    """
    n_s = geom.station_x.size
    n_full = asm.DOFS_PER_STATION * n_s
    st_d, st_s = geom.dropper_station, geom.support_station
    dc, dm = asm.full_dof(st_d, 0), asm.full_dof(st_d, 1)
    k_arm = spec.steady_arm.vertical_stiffness_N_per_m
    k_sup = spec.supports.messenger_vertical_stiffness_N_per_m
    arm = asm.full_dof(st_s[arm_support], 0)
    mess = asm.full_dof(st_s, 1)
    f = np.zeros(n_full)
    np.add.at(f, dm, k_d * delta)
    np.add.at(f, dc, -k_d * delta)
    f[mess] += k_sup * e_sup
    f[arm] += k_arm * e_arm[arm_support]
    free_of_full, full_of_free = asm.free_map(n_full, constrained)
    k = k_full.tocsr()
    u = np.zeros(n_full)
    if np.any(f):
        kff = k[full_of_free][:, full_of_free].tocsc()
        u[full_of_free] = splu(kff).solve(f[full_of_free])
    reaction = k @ u - f  # nonzero only at the constrained DOFs
    uc, um = u[0::4], u[2::4]
    q_c = target.contact.copy()
    q_m = target.messenger.copy()
    q_c[0::2] += uc
    q_c[1::2] += u[1::4]
    q_m[0::2] += um
    q_m[1::2] += u[3::4]
    force = target.dropper_force_N + k_d * (um[st_d] - uc[st_d] - delta)
    length = target.dropper_length_m + um[st_d] - uc[st_d]
    rc = target.contact_support_force_N.copy()
    rc[arm_support] += k_arm * (e_arm[arm_support] - uc[st_s[arm_support]])
    rm = target.messenger_support_force_N + k_sup * (e_sup - um[st_s])
    for d in constrained.tolist():
        station, wire = divmod(d, asm.DOFS_PER_STATION)
        j = int(np.nonzero(st_s == station)[0][0])
        (rc if wire == 0 else rm)[j] += reaction[d]
    _check_built(geom, force, length, q_c[0::2], q_m[0::2])
    return statics.VerticalDesign(q_c, q_m, force, length, rc, rm, target.iterations)


def _check_built(geom: CatenaryGeometry, force: np.ndarray, length: np.ndarray,
                 zc: np.ndarray, zm: np.ndarray) -> None:
    for j in np.nonzero(length <= 0.0)[0]:
        raise ModelError(f"built line: no static solution: the dropper at x = "
                         f"{geom.dropper_x[j]:.2f} m has non-positive length "
                         f"({length[j]:.4f} m)")
    gap = zm - zc
    if np.any(gap <= 0.0):
        i = int(np.argmin(gap))
        raise ModelError(f"built line: no static solution: the contact wire touches the "
                         f"messenger at x = {geom.station_x[i]:.2f} m")
    for j in np.nonzero(force <= 0.0)[0]:
        raise ModelError(f"built line: no static solution with taut droppers: the dropper "
                         f"at x = {geom.dropper_x[j]:.2f} m would be in compression "
                         f"({force[j]:.1f} N)")
