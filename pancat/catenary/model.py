"""The catenary finite-element model: geometry, design state and plane matrices.

`build_model(spec, element_size_m=None, planes="vertical")` meshes the line, runs the
form-finding (`statics`), and assembles, for each simulated plane, the mass and stiffness
matrices about the design state (free DOFs only, sparse and LAPACK band storage).

Physics of each plane (DOF layout in `assembly`):
- vertical: both wires as tensioned Hermite beams (T, EI), droppers as axial springs k
  between messenger and contact wire (slack handled by the integrator), steady arms as
  vertical springs and lumped masses on the contact wire, messenger support springs,
  lumped clamp and dropper masses (half a dropper at each end).
- lateral: the same wires with their lateral EI, droppers as pendulums of stiffness F0/L
  (static tension over length) between the wires, steady arms and messenger supports as
  lateral springs, the same lumped masses. The planes couple only through loads (contact,
  wind): in the small-displacement model about the design state no stiffness or mass term
  couples them, so a vertical-only run builds and steps the vertical plane alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp

from pancat.catenary import assembly as asm
from pancat.catenary import curved, statics
from pancat.catenary.banded import BandedCholesky
from pancat.catenary.geometry import CatenaryGeometry, build_geometry
from pancat.catenary.spec import CatenarySpec

if TYPE_CHECKING:
    from pancat.catenary.statics import VerticalDesign
    from pancat.pantograph.track import TrackAlignment

PLANES = ("vertical", "both")


@dataclass
class PlaneModel:
    """Matrices of one plane about the design state (free DOFs only).

    Attributes:
        plane: "vertical" or "lateral".
        free_of_full: free index of each full DOF or -1, shape (n_full,).
        full_of_free: full DOF of each free DOF, shape (n,).
        mass, stiffness: sparse CSR, shape (n, n) [kg, N/m].
        mass_band, stiffness_band: lower band storage, shape (kd + 1, n).
        design_full: design (static) configuration, absolute [m] and slopes, (n_full,).
        load_matrix: per wire (asm.CONTACT, asm.MESSENGER): consistent nodal loads of a
            load per length given at the stations, sparse CSR shape (n, n_s).
    """

    plane: str
    free_of_full: np.ndarray
    full_of_free: np.ndarray
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    mass_band: np.ndarray
    stiffness_band: np.ndarray
    design_full: np.ndarray
    load_matrix: dict[int, sp.csr_matrix]

    @property
    def n_dof(self) -> int:
        return self.full_of_free.size


@dataclass
class CatenaryModel:
    """A built catenary (see module docstring).

    Attributes:
        spec, geometry, element_size_m: the description, stations, element size [m].
        vertical: the vertical plane; lateral: the lateral plane or None.
        lateral_design_full: lateral design shape y [m] and slopes, (n_full,), always
            computed (a vertical-only model still knows where the stagger puts the wire).
        design: vertical form-finding result (`statics.VerticalDesign`).
        dropper_stiffness_N_per_m: axial stiffness of each dropper, shape (n_d,).
        arm_support: indices of the supports carrying a steady arm.
        contact_pull_off_N, messenger_pull_off_N: lateral support forces, (n_spans+1,).
        static_residual: |K q - f| / |f| of the design state in the assembled model.
        design_error_m: max |z - z_design| of the contact wire at droppers and supports
            after an independent solve of the assembled model [m].
        surface_offset: a `profile.ContactSurfaceOffset` the contact adds to the wire
            height (short-wavelength profile, wear), or None (the ideal line).
        line: what was built in (`pancat.catenary.line.BuiltLine`), or None (ideal line).
    """

    spec: CatenarySpec
    geometry: CatenaryGeometry
    element_size_m: float
    vertical: PlaneModel
    lateral: PlaneModel | None
    lateral_design_full: np.ndarray
    design: statics.VerticalDesign
    dropper_stiffness_N_per_m: np.ndarray
    arm_support: np.ndarray
    contact_pull_off_N: np.ndarray
    messenger_pull_off_N: np.ndarray
    static_residual: float
    design_error_m: float
    surface_offset: object | None = None
    line: object | None = None

    def derived(self, key: tuple[Any, ...], build: Callable[[], Any]) -> Any:
        """A value that depends on the built model alone (`key` names it), made by
        `build` once and kept on the model: a model is never changed once built, so its
        wire stencils and static solver are shared by everything that uses it. A new
        model (`dataclasses.replace` included) starts without any."""
        kept: dict[tuple[Any, ...], Any] = self.__dict__.setdefault("_pancat_derived", {})
        if key not in kept:
            kept[key] = build()
        return kept[key]

    @property
    def rayleigh(self) -> tuple[float, float]:
        """(alpha [1/s], beta [s]) of C = alpha M + beta K."""
        d = self.spec.damping
        return d.rayleigh_alpha_per_s, d.rayleigh_beta_s

    @property
    def n_dof(self) -> int:
        """Total DOFs of the simulated planes."""
        return self.vertical.n_dof + (self.lateral.n_dof if self.lateral else 0)


def build_model(spec: CatenarySpec, element_size_m: float | None = None,
                planes: str = "vertical", track: TrackAlignment | None = None) -> CatenaryModel:
    """Mesh, form-find and assemble a catenary.

    Args:
        spec: the catenary description.
        element_size_m: maximum element size [m]; default ``spec.mesh.element_size_m``.
        planes: "vertical" (vertical plane only) or "both" (vertical and lateral).
        track: a `pancat.pantograph.track.TrackAlignment` the line stands along (curved,
            canted; `pancat.catenary.curved`), or None for straight, level track.

    Raises:
        ValueError: bad ``planes`` or element size.
        ModelError: the design state does not exist (dropper in compression) or the model
            is singular (no supports).
    """
    return build_model_from(spec, element_size_m, planes, track=track)


def build_model_from(spec: CatenarySpec, element_size_m: float | None = None,
                     planes: str = "vertical", geometry: CatenaryGeometry | None = None,
                     adjust: Callable[..., VerticalDesign] | None = None,
                     track: TrackAlignment | None = None) -> CatenaryModel:
    """`build_model` with an optional given geometry and a built-state adjustment.

    Args:
        geometry: the stations and design targets (`build_geometry` of spec by default).
        adjust: None, or callable(geom, design, k_full, k_d, arm_support, constrained) ->
            `statics.VerticalDesign`: the state the line is *built* in, replacing the
            form-found design as reference state and preloads (the matrices stay those of
            the form-found design; `pancat.catenary.line`).
        track: the track alignment (see `build_model`), or None.
    """
    if planes not in PLANES:
        raise ValueError(f"planes must be one of {PLANES}, got {planes!r}")
    h = spec.mesh.element_size_m if element_size_m is None else float(element_size_m)
    if not 0.0 < h <= spec.spans.length_m / 2:
        raise ValueError(f"element_size_m must be in (0, span/2], got {element_size_m!r}")
    geom = build_geometry(spec, h) if geometry is None else geometry
    if track is not None:
        geom = curved.curved_geometry(geom, track)
    x, n_s = geom.station_x, geom.station_x.size
    n_full = asm.DOFS_PER_STATION * n_s
    lw, (kc, mc), (km, mm) = vertical_wire_matrices(spec, x, geom)
    pinned = spec.supports.line_ends == "pinned"
    n_sup = geom.support_x.size
    arm_support = np.arange(1, n_sup - 1) if pinned else np.arange(n_sup)
    design = statics.form_find_vertical(
        spec, geom, {"contact": (kc, lw), "messenger": (km, lw)}, arm_support)
    d = spec.droppers
    k_d = (np.full(geom.dropper_x.size, d.axial_stiffness_N_per_m)
           if d.axial_stiffness_N_per_m is not None else d.axial_rigidity_N
           / design.dropper_length_m)
    st0, st1 = geom.support_station[0], geom.support_station[-1]
    constrained = (np.array([asm.full_dof(s, w) for s in (st0, st1) for w in (0, 1)])
                   if pinned else np.zeros(0, dtype=np.int64))
    mass_full = _mass_full(spec, geom, design, arm_support, mc, mm)
    built = design
    if adjust is not None:
        k_full = _vertical_stiffness(spec, geom, arm_support, kc, km, k_d)
        built = adjust(geom, design, k_full, k_d, arm_support, constrained)
    vert, residual, error = _vertical_plane(spec, geom, built, arm_support, kc, km, k_d,
                                            mass_full, lw, constrained)
    lat_k_wires = _lateral_wires_and_droppers(spec, geom, design)
    if track is None:
        y_full, pull_c, pull_m = statics.form_find_lateral(lat_k_wires, geom, constrained)
    else:
        tensions = (spec.contact_wire.tension_N, spec.messenger_wire.tension_N)
        load = curved.curvature_loads(geom, track, tensions, lw)
        y_full, pull_c, pull_m = curved.form_find_lateral_curved(lat_k_wires, geom,
                                                                 constrained, load)
    lateral = None
    if planes == "both":
        k_lat = lat_k_wires + _support_springs(spec, geom, arm_support, "lateral", n_full)
        lateral = _plane("lateral", k_lat, mass_full, y_full, lw, constrained, n_s)
    return CatenaryModel(spec, geom, h, vert, lateral, y_full, built, k_d, arm_support,
                         pull_c, pull_m, residual, error)


def contact_wire_properties(spec: CatenarySpec, geom: CatenaryGeometry | None,
                            lateral: bool = False) -> tuple[Any, Any]:
    """(mass per length [kg/m], EI [N m^2]) of the contact wire: scalars, or per element
    (n_s - 1,) when the geometry carries a wear profile (mass ~ r, EI ~ r^2)."""
    cw = spec.contact_wire
    ei = cw.lateral_bending_stiffness_N_m2 if lateral else cw.bending_stiffness_N_m2
    r = None if geom is None else geom.contact_section_fraction
    if r is None:
        return cw.mass_per_length_kg_per_m, ei
    return cw.mass_per_length_kg_per_m * r, ei * r**2


def vertical_wire_matrices(spec: CatenarySpec, x: np.ndarray,
                           geom: CatenaryGeometry | None = None
                           ) -> tuple[sp.csr_matrix, tuple[sp.csr_matrix, sp.csr_matrix],
                                      tuple[sp.csr_matrix, sp.csr_matrix]]:
    """(load matrix, (K, M) of the contact wire, (K, M) of the messenger), vertical plane."""
    cw, mw = spec.contact_wire, spec.messenger_wire
    m_c, ei_c = contact_wire_properties(spec, geom)
    return (asm.wire_load_matrix(x),
            asm.wire_matrices(x, cw.tension_N, m_c, ei_c),
            asm.wire_matrices(x, mw.tension_N, mw.mass_per_length_kg_per_m,
                              mw.bending_stiffness_N_m2))


def _mass_full(spec: CatenarySpec, geom: CatenaryGeometry, design: VerticalDesign,
               arm_support: np.ndarray, mc: sp.csr_matrix, mm: sp.csr_matrix) -> sp.csr_matrix:
    n_s = geom.station_x.size
    lumped_c, lumped_m = statics.contact_point_masses(spec, geom, arm_support,
                                                      design.dropper_length_m)
    st = np.arange(n_s)
    n_full = asm.DOFS_PER_STATION * n_s
    lumped = asm.point_springs(n_full, np.concatenate([asm.full_dof(st, 0), asm.full_dof(st, 1)]),
                               np.concatenate([lumped_c, lumped_m]))
    return asm.embed_wire(mc, 0, n_s) + asm.embed_wire(mm, 1, n_s) + lumped


def _support_springs(spec: CatenarySpec, geom: CatenaryGeometry, arm_support: np.ndarray,
                     plane: str, n_full: int) -> sp.csr_matrix:
    sa, su = spec.steady_arm, spec.supports
    if plane == "vertical":
        k_arm, k_mess = sa.vertical_stiffness_N_per_m, su.messenger_vertical_stiffness_N_per_m
    else:
        k_arm, k_mess = sa.lateral_stiffness_N_per_m, su.messenger_lateral_stiffness_N_per_m
    st_arm = geom.support_station[arm_support]
    dofs = np.concatenate([asm.full_dof(st_arm, 0), asm.full_dof(geom.support_station, 1)])
    k = np.concatenate([np.full(st_arm.size, k_arm), np.full(geom.support_station.size, k_mess)])
    return asm.point_springs(n_full, dofs, k)


def _interleave(contact: np.ndarray, messenger: np.ndarray) -> np.ndarray:
    """Two single-wire vectors (2 n_s,) into the 4-DOF layout (4 n_s,)."""
    out = np.empty(2 * contact.size)
    out[0::4], out[1::4] = contact[0::2], contact[1::2]
    out[2::4], out[3::4] = messenger[0::2], messenger[1::2]
    return out


def _vertical_stiffness(spec: CatenarySpec, geom: CatenaryGeometry, arm_support: np.ndarray,
                        kc: sp.csr_matrix, km: sp.csr_matrix, k_d: np.ndarray
                        ) -> sp.csr_matrix:
    """Vertical stiffness of the whole line in the 4-DOF layout (all DOFs) [N/m]."""
    n_s = geom.station_x.size
    n_full = asm.DOFS_PER_STATION * n_s
    st_d = geom.dropper_station
    dc, dm = asm.full_dof(st_d, 0), asm.full_dof(st_d, 1)
    return (asm.embed_wire(kc, 0, n_s) + asm.embed_wire(km, 1, n_s)
            + asm.two_node_springs(n_full, dm, dc, k_d)
            + _support_springs(spec, geom, arm_support, "vertical", n_full))


def _vertical_plane(spec: CatenarySpec, geom: CatenaryGeometry, design: VerticalDesign,
                    arm_support: np.ndarray, kc: sp.csr_matrix, km: sp.csr_matrix,
                    k_d: np.ndarray, mass_full: sp.csr_matrix, lw: sp.csr_matrix,
                    constrained: np.ndarray) -> tuple[PlaneModel, float, float]:
    n_s = geom.station_x.size
    n_full = asm.DOFS_PER_STATION * n_s
    k_full = _vertical_stiffness(spec, geom, arm_support, kc, km, k_d)
    q = _interleave(design.contact, design.messenger)
    f = _vertical_loads(spec, geom, design, arm_support, k_d, mass_full, q, n_full)
    plane = _plane("vertical", k_full, mass_full, q, lw, constrained, n_s)
    residual, error = _check_statics(plane, k_full, f, q, geom)
    return plane, residual, error


def _vertical_loads(spec: CatenarySpec, geom: CatenaryGeometry, design: VerticalDesign,
                    arm_support: np.ndarray, k_d: np.ndarray, mass_full: sp.csr_matrix,
                    q: np.ndarray, n_full: int) -> np.ndarray:
    """Gravity plus the preloads (dropper rest lengths, support springs) [N], (n_full,)."""
    n_s = geom.station_x.size
    ones = np.zeros(n_full)
    ones[asm.full_dof(np.arange(n_s), 0)] = 1.0
    ones[asm.full_dof(np.arange(n_s), 1)] = 1.0
    f: np.ndarray = -statics.GRAVITY * (mass_full @ ones)
    st_d = geom.dropper_station
    pre = k_d * design.dropper_length_m - design.dropper_force_N
    np.add.at(f, asm.full_dof(st_d, 1), pre)
    np.add.at(f, asm.full_dof(st_d, 0), -pre)
    sa, su = spec.steady_arm, spec.supports
    arm = asm.full_dof(geom.support_station[arm_support], 0)
    f[arm] += design.contact_support_force_N[arm_support] + sa.vertical_stiffness_N_per_m * q[arm]
    mess = asm.full_dof(geom.support_station, 1)
    f[mess] += design.messenger_support_force_N + su.messenger_vertical_stiffness_N_per_m * q[mess]
    return f


def _check_statics(plane: PlaneModel, k_full: sp.csr_matrix, f: np.ndarray, q: np.ndarray,
                   geom: CatenaryGeometry) -> tuple[float, float]:
    """Residual of the design state and error of an independent solve of the model."""
    free, fixed = plane.full_of_free, np.nonzero(plane.free_of_full < 0)[0]
    k_full = k_full.tocsr()
    rhs = f[free] - k_full[free][:, fixed] @ q[fixed]
    residual = np.linalg.norm(k_full[free] @ q - f[free]) / np.linalg.norm(f[free])
    solved = q.copy()
    solved[free] = BandedCholesky(plane.stiffness_band, "static stiffness").solve(rhs)
    st = np.concatenate([geom.dropper_station, geom.support_station])
    dofs = asm.full_dof(st, 0)
    return float(residual), float(np.max(np.abs(solved[dofs] - q[dofs])))


def _lateral_wires_and_droppers(spec: CatenarySpec, geom: CatenaryGeometry,
                                design: VerticalDesign) -> sp.csr_matrix:
    x, n_s = geom.station_x, geom.station_x.size
    n_full = asm.DOFS_PER_STATION * n_s
    cw, mw = spec.contact_wire, spec.messenger_wire
    m_c, ei_c = contact_wire_properties(spec, geom, lateral=True)
    kc, _ = asm.wire_matrices(x, cw.tension_N, m_c, ei_c)
    km, _ = asm.wire_matrices(x, mw.tension_N, mw.mass_per_length_kg_per_m,
                              mw.lateral_bending_stiffness_N_m2)
    st_d = geom.dropper_station
    pendulum = design.dropper_force_N / design.dropper_length_m
    return (asm.embed_wire(kc, 0, n_s) + asm.embed_wire(km, 1, n_s)
            + asm.two_node_springs(n_full, asm.full_dof(st_d, 1), asm.full_dof(st_d, 0),
                                   pendulum))


def _plane(name: str, k_full: sp.csr_matrix, m_full: sp.csr_matrix, design_full: np.ndarray,
           lw: sp.csr_matrix, constrained: np.ndarray, n_s: int) -> PlaneModel:
    n_full = k_full.shape[0]
    free_of_full, full_of_free = asm.free_map(n_full, constrained)
    k = k_full.tocsr()[full_of_free][:, full_of_free].tocsr()
    m = m_full.tocsr()[full_of_free][:, full_of_free].tocsr()
    loads = {w: asm.embed_wire(lw, w, n_s)[full_of_free].tocsr() for w in (0, 1)}
    return PlaneModel(name, free_of_full, full_of_free, m, k, asm.lower_banded(m),
                      asm.lower_banded(k), design_full, loads)
