"""Form-finding and static solutions of the catenary.

Vertical form-finding (the design state): the contact wire, loaded by its weight and the
masses hanging on it, is solved with its height prescribed at every dropper and support
(pre-sag included). The reactions are the dropper tensions and the forces the steady arms
carry at the masts (so there is no dip there). The messenger is then solved under its
weight and the dropper tensions with its height prescribed at the supports; dropper
lengths follow as messenger minus contact-wire height. Dropper masses depend on the
lengths, so the two solves repeat until the lengths settle (a few iterations).

Lateral form-finding: the whole lateral system (wires, dropper pendulum stiffness F/L) is
solved with both wires held at their stagger at every support; the reactions are the
pull-off forces held by the steady arms and the messenger supports.

The design state becomes the reference of the linear dynamic model: dropper tensions and
support forces are preloads that balance gravity there, so a dynamic run started at rest
from it stays at rest.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from pancat.catenary import assembly as asm
from pancat.catenary.geometry import CatenaryGeometry
from pancat.catenary.spec import CatenarySpec
from pancat.constants import GRAVITY_MS2
from pancat.errors import ModelError

GRAVITY = GRAVITY_MS2  # standard gravity [m/s^2] (`pancat.constants`)
_MAX_ITER = 20
_LENGTH_TOL = 1e-9  # [m] dropper-length convergence of the form-finding


def solve_prescribed(k: sp.spmatrix, f: np.ndarray, idx: np.ndarray,
                     values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve K x = f + R with x[idx] = values; R is nonzero only at idx.

    Returns:
        (x, reactions): x shape (n,); reactions `R[idx]` [N], shape (len(idx),).
    """
    n = k.shape[0]
    mask = np.ones(n, dtype=bool)
    mask[idx] = False
    free = np.nonzero(mask)[0]
    x = np.zeros(n)
    x[idx] = values
    k = k.tocsr()
    rhs = f[free] - k[free][:, idx] @ values
    try:
        x[free] = splu(k[free][:, free].tocsc()).solve(rhs)
    except RuntimeError as exc:
        raise ModelError(f"form-finding: singular wire system ({exc})") from None
    return x, k[idx] @ x - f[idx]


@dataclass(frozen=True)
class VerticalDesign:
    """Vertical design state of both wires (2 DOFs per station: height [m], slope).

    Attributes:
        contact: contact wire heights and slopes, shape (2 n_s,).
        messenger: messenger heights and slopes, shape (2 n_s,).
        dropper_force_N: dropper tensions (mean of the bar), shape (n_d,).
        dropper_length_m: dropper lengths, shape (n_d,).
        contact_support_force_N: upward force on the contact wire at each support (steady
            arm, or anchor at pinned ends), shape (n_spans + 1,).
        messenger_support_force_N: upward force on the messenger at each support, shape
            (n_spans + 1,).
        iterations: form-finding iterations used.
    """

    contact: np.ndarray
    messenger: np.ndarray
    dropper_force_N: np.ndarray
    dropper_length_m: np.ndarray
    contact_support_force_N: np.ndarray
    messenger_support_force_N: np.ndarray
    iterations: int


def contact_point_masses(spec: CatenarySpec, geom: CatenaryGeometry, arm_support: np.ndarray,
                         dropper_length: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lumped masses [kg] at the contact-wire and messenger stations, shapes (n_s,) each.

    Droppers: half their mass at each end, plus the clamps; steady arms at the contact
    wire of the supports listed in ``arm_support``.
    """
    d = spec.droppers
    n_s = geom.station_x.size
    half = 0.5 * d.mass_per_length_kg_per_m * dropper_length
    mc, mm = np.zeros(n_s), np.zeros(n_s)
    np.add.at(mc, geom.dropper_station, d.contact_clamp_mass_kg + half)
    np.add.at(mm, geom.dropper_station, d.messenger_clamp_mass_kg + half)
    np.add.at(mc, geom.support_station[arm_support], spec.steady_arm.mass_kg)
    return mc, mm


def form_find_vertical(spec: CatenarySpec, geom: CatenaryGeometry, wires: dict[str, Any],
                       arm_support: np.ndarray) -> VerticalDesign:
    """Vertical form-finding (see module docstring).

    Args:
        wires: ``{"contact": (K, L), "messenger": (K, L)}`` single-wire stiffness and load
            matrices of the vertical plane (2 DOFs per station).
        arm_support: indices of the supports carrying a steady arm.
    """
    st_s, st_d = geom.support_station, geom.dropper_station
    (kc, lc), (km, lm) = wires["contact"], wires["messenger"]
    ones = np.ones(geom.station_x.size)
    if geom.contact_section_fraction is None:
        wc = -GRAVITY * spec.contact_wire.mass_per_length_kg_per_m * (lc @ ones)
    else:  # a worn wire: the consistent weight of its mass per element
        _, m_c = asm.wire_matrices(geom.station_x, 0.0, spec.contact_wire.mass_per_length_kg_per_m
                                   * geom.contact_section_fraction, 0.0)
        unit = np.zeros(2 * ones.size)
        unit[0::2] = 1.0
        wc = -GRAVITY * (m_c @ unit)
    wm = -GRAVITY * spec.messenger_wire.mass_per_length_kg_per_m * (lm @ ones)
    length = np.full(st_d.size, spec.geometry.encumbrance_m)
    idx_c = 2 * np.concatenate([st_s, st_d])
    val_c = np.concatenate([geom.contact_support_z, geom.contact_dropper_z])
    for it in range(1, _MAX_ITER + 1):
        mc, mm = contact_point_masses(spec, geom, arm_support, length)
        fc = wc.copy()
        fc[0::2] -= GRAVITY * mc
        zc, rc = solve_prescribed(kc, fc, idx_c, val_c)
        force = rc[st_s.size:]
        fm = wm.copy()
        fm[0::2] -= GRAVITY * mm
        np.add.at(fm, 2 * st_d, -force)
        zm, rm = solve_prescribed(km, fm, 2 * st_s, geom.messenger_support_z)
        new_length = zm[2 * st_d] - zc[2 * st_d]
        done = np.max(np.abs(new_length - length), initial=0.0) < _LENGTH_TOL
        length = new_length
        if done:
            _check_design(geom, force, length)
            return VerticalDesign(zc, zm, force, length, rc[: st_s.size], rm, it)
    raise ModelError(f"form-finding: dropper lengths did not settle in {_MAX_ITER} iterations")


def _check_design(geom: CatenaryGeometry, force: np.ndarray, length: np.ndarray) -> None:
    for j in np.nonzero(force <= 0.0)[0]:
        raise ModelError(f"form-finding: dropper at x = {geom.dropper_x[j]:.2f} m would be in "
                         f"compression ({force[j]:.1f} N) in the design state")
    for j in np.nonzero(length <= 0.0)[0]:
        raise ModelError(f"form-finding: dropper at x = {geom.dropper_x[j]:.2f} m has "
                         f"non-positive length ({length[j]:.3f} m): messenger below the "
                         "contact wire")


def form_find_lateral(k_lat_full: sp.spmatrix, geom: CatenaryGeometry,
                      constrained: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lateral static shape with both wires held at their stagger at every support.

    Args:
        k_lat_full: lateral stiffness in the 4-DOF layout (all DOFs), shape (n_full, n_full).
        constrained: full DOFs fixed at their support position (line ends).

    Returns:
        (y_full (n_full,) [m, rad], contact pull-off (n_spans+1,) [N], messenger pull-off
        (n_spans+1,) [N]): pull-off is the lateral force the support applies to the wire.
    """
    st = geom.support_station
    idx = np.concatenate([4 * st, 4 * st + 2])
    val = np.concatenate([geom.contact_support_y, geom.messenger_support_y])
    if not set(constrained.tolist()) <= set(idx.tolist()):
        raise ModelError("lateral form-finding: a constrained DOF is not at a support")
    y, r = solve_prescribed(k_lat_full, np.zeros(k_lat_full.shape[0]), idx, val)
    return y, r[: st.size], r[st.size:]
