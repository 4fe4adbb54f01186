"""How the default CX coefficients were chosen (they are NOT measured; the paper does not
print its Figure 4). This module regenerates `wind/data/cx_coefficients.toml`.

Method: the cross-flow (independence) principle on each member at the Table 1 pose,
with member sizes estimated for a CX-like pantograph (assumptions, listed in MEMBERS).
For a slender member of axis a (in the x-z plane, elevation theta), width d, length l,
drag coefficient c_d, in a horizontal relative flow of unit direction e = (-cos psi,
sin psi, 0), the force per unit dynamic pressure is c_d d l |e_n| e_n with
e_n = e - (e.a) a. Its longitudinal (aft) and vertical parts are the tables:
    C_D A = c_d d l n cos(psi) sin^2(theta),   C_L A = c_d d l n cos(psi) sin(theta) cos(theta),
    n = sqrt(cos^2(psi) sin^2(theta) + sin^2(psi)).
The cross-wind raises n: the arms' forces grow with yaw, the lower arm lifts and the top
arm pushes down (as Section 2.2 says). The bow (a bar along y) takes
C_D A = c_d A cos(psi)|cos(psi)| and C_L A = c_l A cos(psi)|cos(psi)|; compact parts
(knee, fixed frame) a drag c_d A along the flow, whose aft part is c_d A cos(psi).
Couples are zero: each member's aerodynamic centre is its midpoint, which is where
Table 1 puts its centre of mass (the application point).

Calibration: c_l of the bow is the one free number. It is set so that the coupled mean
contact force of Pombo's case (c) (300 km/h, 20 m/s cross-wind, yaw 13.5 deg, V_rel
85.7 m/s) exceeds that of case (a) (no aerodynamics) by 50 N, the paper's "about 50 N".
The rise is not S itself: a settled CX passes 0.968 of S to a fixed wire (head
suspension in series with the frame), and the uplift raises the mean working height of
(c) by ~18 mm over (a), where the static force falls at ~178 N/m (slope correction 0.942,
both measured on the short Pombo line of tests/test_windcoupling_pombo.py, which checks
rise = transfer x S + slope terms within 5 %). So S (Eq. 7) is set to 50 / (0.968 x 0.942)
= 54.8 N, with the Jacobians of `wind.cx_kinematics` (the simulated MuJoCo model's
reconstruction, checked against it in tests/test_windcoupling_calibration.py) at the
mean working height of case (c), strip 3.240 m above the base attachment. (The earlier
calibration, S = 50 N with an approximate planar kinematics at the Table 1 lower-arm angle,
gave S = 64.9 N on the simulated model and a 56-59 N rise.) S grows with the cross-wind,
the trend Section 2.2 reports; the trend's sign depends on the arm sizes (thin top arm,
stout lower arm), which are estimates.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from wind import cx_kinematics as kin

YAW_DEG = tuple(range(0, 181, 10))
# the two transfer factors: measured on the short Pombo line (see the module doc)
_RISE, _TRANSFER, _SLOPE = 50.0, 0.968, 0.942
CALIBRATION = {"train_speed_kmh": 300.0, "wind_speed_ms": 20.0, "air_density_kg_m3": 1.225,
               "strip_height_m": 3.240, "target_mean_force_rise_N": _RISE,
               "head_suspension_transfer": _TRANSFER, "slope_correction": _SLOPE,
               "target_uplift_N": round(_RISE / (_TRANSFER * _SLOPE), 2)}
_LINK = kin.assemble(kin.THETA_LOWER0)["lower_link"]
_CHORD = _LINK.point(kin.SJ2_LINK) - _LINK.point(kin.SJ1_LINK)
LINK_ELEVATION = math.atan2(_CHORD[1], _CHORD[0])  # [rad], lower link's joint line, Table 1

# name: (Table 4 label, file, body, point, identified, kind, params, source text)
MEMBERS = {
    "fixed_frame": ("", "", "base", (0.0, 0.0, 0.0), True, "compact", {"cda": 0.12},
                    "base frame and insulator tops: compact bluff body, C_D A = 0.12 m^2 "
                    "(estimate); no Table 4 load (prescribed base), seen by the balance"),
    "lower_arm": ("Wind force lower arm", "Wind_Lower_Arm.DAT", "lower_arm", (0.0, 0.0, 0.0),
                  True, "member", {"theta": kin.THETA_LOWER0, "cd": 1.2, "d": 0.15, "l": 1.64},
                  "cross-flow: box arm with its spring housing 1.64 m x 0.15 m, c_d = 1.2, "
                  "elevation 19.6 deg"),
    "top_arm": ("Wind force top arm", "Wind_Top_Arm.DAT", "top_arm", (0.0, 0.0, 0.0), True,
                "member", {"theta": kin.THETA_TOP0, "cd": 1.2, "d": 0.05, "l": 2.02},
                "cross-flow: light tube frame 2.02 m x 0.05 m, c_d = 1.2, elevation -20.7 deg"),
    "knee_joint": ("Wind force knee joint", "Wind_Knee_Joint.DAT", "lower_arm",
                   (0.82, 0.0, 0.0), True, "compact", {"cda": 0.03},
                   "knee hinge: compact bluff body, C_D A = 0.03 m^2 (estimate)"),
    "low_lever": ("Wind force low lever", "Wind_Low_Lever.DAT", "base", (-0.2, 0.0, 0.132),
                  False, "member", {"theta": LINK_ELEVATION, "cd": 1.2, "d": 0.04, "l": 1.30},
                  "Section 2.2's secondary lever (CFD there, drag and lift only): cross-flow "
                  "on the lower link, 1.30 m x 0.04 m, c_d = 1.2; on the prescribed base it "
                  "does nothing to the dynamics"),
    "pan_head": ("Wind force pan head", "Wind_Pan_Head.DAT", "stabilisation_arm",
                 (0.0, 0.0, 0.0), False, "bow", {"cd": 1.2, "area": 0.16},
                 "bow: bar along y, frontal area 1.6 m x 0.10 m, c_d = 1.2; lift coefficient "
                 "c_l calibrated (see [calibration]); not identified in Section 2.2"),
}


def component_tables(kind: str, params: dict[str, float], yaw_rad: np.ndarray,
                     head_lift: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C_D A, C_L A, C_M A h) over yaw_rad (n,) for one member (see module doc)."""
    c = np.cos(yaw_rad)
    zero = np.zeros_like(yaw_rad)
    if kind == "compact":
        return params["cda"] * c, zero, zero
    if kind == "bow":
        shape = c * np.abs(c) * params["area"]
        return params["cd"] * shape, head_lift * shape, zero
    s_th, c_th = math.sin(params["theta"]), math.cos(params["theta"])
    n = np.sqrt(c**2 * s_th**2 + np.sin(yaw_rad) ** 2)
    k = params["cd"] * params["d"] * params["l"]
    return k * n * c * s_th**2, k * n * c * s_th * c_th, zero


def tables(head_lift: float) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """All components' tables on YAW_DEG for a bow lift coefficient head_lift [-]."""
    yaw = np.radians(np.asarray(YAW_DEG, float))
    return {name: component_tables(m[5], m[6], yaw, head_lift) for name, m in MEMBERS.items()}


def calibration_uplift(head_lift: float) -> float:
    """Uplift S [N] of the tables at the calibration condition (its working height)."""
    from wind.pantograph_aero import aerodynamic_uplift, relative_flow

    v = CALIBRATION["train_speed_kmh"] / 3.6
    v_rel, yaw = relative_flow(v, (0.0, CALIBRATION["wind_speed_ms"], 0.0))
    q = 0.5 * CALIBRATION["air_density_kg_m3"] * v_rel**2
    jac = kin.planar_jacobians(kin.alpha_for_strip_height(CALIBRATION["strip_height_m"]))
    grid = np.radians(np.asarray(YAW_DEG, float))
    tab = tables(head_lift)
    names = list(MEMBERS)
    coef = np.array([[np.interp(yaw, grid, tab[n][i]) for i in range(3)] for n in names])
    j = np.array([jac[n] for n in names])
    return aerodynamic_uplift(-q * coef[:, 0], q * coef[:, 1], q * coef[:, 2], j,
                              jac["contact"])


def calibrated_head_lift() -> float:
    """Bow lift coefficient c_l [-] giving the target uplift (S is linear in c_l)."""
    s0, s1 = calibration_uplift(0.0), calibration_uplift(1.0)
    return (CALIBRATION["target_uplift_N"] - s0) / (s1 - s0)


HEADER = """\
# Default pressure coefficients of the CX pantograph components: CHOSEN, NOT MEASURED.
#
# Pombo et al. (2009) identified their coefficients in the Politecnico di Milano wind
# tunnel but did not print them (Figure 4). These tables are a physically sound stand-in:
# the cross-flow principle on each member at the Table 1 pose, with member sizes
# ESTIMATED for a CX-like pantograph (see each component's `source`), and one free number,
# the bow's lift coefficient, calibrated so that the coupled mean contact force of Pombo's
# case (c) (300 km/h, 20 m/s cross-wind) exceeds case (a)'s (no aerodynamics) by 50 N, the
# paper's reported rise. For that the aerodynamic uplift S (Eq. 7) is set to
# target_mean_force_rise_N / (head_suspension_transfer x slope_correction) = 54.8 N: a
# settled CX passes 0.968 of S to the wire, and the static force falls as the uplift
# raises the mean working height (factor 0.942), both measured on the short Pombo line
# (tests/test_windcoupling_pombo.py). S uses the Jacobians of wind/cx_kinematics.py, the
# simulated MuJoCo model's own reconstruction (tests/test_windcoupling_calibration.py
# checks they agree), at strip_height_m (above the base attachment): the mean working
# height of case (c). Not a measurement: a consistent stand-in until Figure 4 is known.
# Regenerate with:  PYTHONPATH=. python -c "from wind.cx_defaults import write_default_file;
#                   write_default_file('wind/data/cx_coefficients.toml')"
#
# Format: yaw_deg is the grid of |yaw| (0 = flow from ahead); per component
#   cd_area_m2        (C_D A) [m^2]  longitudinal force, aft positive
#   cl_area_m2        (C_L A) [m^2]  vertical force, up positive
#   cm_area_height_m3 (C_M A h) [m^3] pitch couple about +y
# body: MuJoCo CX body the load goes to; point_body_m: application point in the body's
# centre-of-mass frame [m] (Table 4); identified: one of Section 2.2's 12 unknowns.
"""


def _fmt(values: Iterable[float]) -> str:
    return "[" + ", ".join(f"{v if abs(v) > 1e-12 else 0.0:.6g}" for v in values) + "]"


def write_default_file(path: str | Path) -> None:
    """Write the default coefficient file (the tables of this module, calibrated)."""
    head_lift = calibrated_head_lift()
    tab = tables(head_lift)
    lines = [HEADER, f"yaw_deg = {_fmt(YAW_DEG)}", "", "[calibration]"]
    lines += [f"{k} = {v}" for k, v in CALIBRATION.items()]
    lines += [f"head_lift_coefficient = {head_lift:.6g}",
              f"uplift_at_calibration_N = {calibration_uplift(head_lift):.6g}", ""]
    for name, m in MEMBERS.items():
        lines += ["[[components]]", f'name = "{name}"', f'table4_load = "{m[0]}"',
                  f'data_file = "{m[1]}"', f'body = "{m[2]}"', f"point_body_m = {_fmt(m[3])}",
                  f"identified = {'true' if m[4] else 'false'}", f'source = "{m[7]}"']
        for key, values in zip(("cd_area_m2", "cl_area_m2", "cm_area_height_m3"), tab[name],
                               strict=True):
            lines.append(f"{key} = {_fmt(values)}")
        lines.append("")
    with open(path, "w") as fh:
        fh.write("\n".join(lines))
