"""Least-squares identification of component pressure coefficients (Section 2.2).

A wind-tunnel test at one yaw angle measures, for each flow speed and working height of the
pantograph, four global quantities: drag D, lift L, pitch moment M about the balance point
and the aerodynamic uplift S. With the sign conventions of `wind.pantograph_aero` each is
linear in the component coefficients (q = 1/2 rho V^2):
    D = q sum CDA_i,  L = q sum CLA_i,
    M = q sum [-(z_i - z_B) CDA_i - (x_i - x_B) CLA_i + CMAh_i],
    S = q sum [-x_i' CDA_i + z_i' CLA_i + pitch_i' CMAh_i] / z_C'.
Unknown coefficients form the columns of the design matrix; known ones (tables) move to
the right-hand side. Rows are weighted by 1 / (noise_rel * |measured value|) (relative
measurement noise), and solved with bounds by scipy.optimize.lsq_linear.

What makes it well posed (checked, never assumed; `rank_and_condition`):
* speeds alone: every condition's four rows are the same rows times q, so the rank is
  <= 4 whatever the number of speeds (the paper's "16 values" determine 4 numbers);
* working heights: D and L rows never change and each height adds at most the M and S
  rows, but on the CX the gain stops at rank 9 for the paper's 12 unknowns (fixed frame,
  lower arm, upper arm, knee x drag, lift, couple), whatever the heights, speeds or yaw:
  the lower arm's centre of mass is the midpoint of its pivot (on the fixed base) and the
  knee, so a force there equals half at the pivot (a fixed-frame force) plus half at the
  knee; the same holds for the top arm between the knee and the head; and couples on one
  rigid body (lower arm and knee) are indistinguishable. The global loads see only the
  point forces at pivot, knee and head and the three bodies' couples: 9 numbers.
* build-up tests make it well posed: the same runs with components removed (the head
  off, the frame alone), `TunnelCondition.removed`. With those, `WELL_POSED_UNKNOWNS` (the
  paper's set with the knee's couple replaced by the bow's lift: a compact hinge carries
  no couple, and the bow's lift is the least-known default) has rank 12.
* yaw angles do not help: the coefficients are per-yaw tables, so each yaw angle is its
  own identification.
An ill-posed design is refused (IllPosedDesign) and the message names the undetermined
combinations of coefficients (the design's null space).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import lsq_linear

from wind import cx_kinematics as kin
from wind.cx_coefficients import CXCoefficients
from wind.errors import IllPosedDesign

KEYS = ("cd_area_m2", "cl_area_m2", "cm_area_height_m3")
PAPER_UNKNOWNS = tuple((c, k) for c in ("fixed_frame", "lower_arm", "top_arm", "knee_joint")
                       for k in KEYS)
WELL_POSED_UNKNOWNS = PAPER_UNKNOWNS[:-1] + (("pan_head", "cl_area_m2"),)
MAX_CONDITION = 1e8
# Build-up runs (components removed), from the whole pantograph to the frame alone;
# "knee_joint" removed means the knee's bluff fittings taken off. With 5 working heights
# and 4 speeds these give 1-sigma errors of 0.3-3 % at 2 % noise (tests); the first three
# alone are rank 12 too, but leave the arms' coefficients with errors larger than
# their values.
BUILD_UP_RUNS = ((), ("pan_head",), ("top_arm", "pan_head"), ("pan_head", "knee_joint"),
                 ("top_arm", "pan_head", "knee_joint"),
                 ("lower_arm", "top_arm", "knee_joint", "pan_head"))


@dataclass(frozen=True)
class TunnelCondition:
    """One wind-tunnel run: flow speed [m/s], yaw [rad], head height [m], and the
    components removed for a build-up test (names; empty = the whole pantograph)."""

    flow_speed_ms: float
    yaw_rad: float
    head_height_m: float
    removed: tuple[str, ...] = ()


@dataclass(frozen=True)
class IdentificationResult:
    """Identified coefficients and the quality of the fit.

    Attributes:
        unknowns: (component, key) per value.
        values: identified coefficients [m^2 or m^3], shape (p,).
        standard_errors: 1-sigma errors from the weighted covariance, shape (p,).
        residuals: weighted residuals [-] (in units of the noise), shape (4 m,).
        rank: numerical rank of the weighted design matrix.
        condition_number: s_max / s_min of the weighted, column-scaled design.
    """

    unknowns: tuple[tuple[str, str], ...]
    values: np.ndarray
    standard_errors: np.ndarray
    residuals: np.ndarray
    rank: int
    condition_number: float


def cx_geometry(head_height_m: float) -> dict[str, Any]:
    """Points (x, z) [m] and Jacobians (x', z', pitch') of the CX components at a head
    height, from `wind.cx_kinematics`; key "contact" holds z_C' [m/rad]."""
    alpha = kin.alpha_for_head_height(head_height_m)
    pose, jac = kin.planar_pose(alpha), kin.planar_jacobians(alpha)
    geo = {n: (float(p[0]), float(p[1])) + jac[n] for n, p in pose.points.items()}
    geo["contact"] = jac["contact"]
    return geo


def _rows(geo: dict[str, Any], name: str, q: float, balance_xz: Sequence[float]) -> np.ndarray:
    """(4, 3): rows D, L, M, S; columns CDA, CLA, CMAh of one component."""
    x, z, dx, dz, dp = geo[name]
    zc = geo["contact"]
    return q * np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                         [-(z - balance_xz[1]), -(x - balance_xz[0]), 1.0],
                         [-dx / zc, dz / zc, dp / zc]])


def design(conditions: Sequence[TunnelCondition], unknowns: Sequence[tuple[str, str]],
           known: CXCoefficients, rho: float = 1.225,
           balance_xz: Sequence[float] = (0.0, 0.0),
           geometry: Callable[[float], dict[str, Any]] = cx_geometry
           ) -> tuple[np.ndarray, np.ndarray]:
    """Design matrix (4 m, p) of the unknowns and the known components' part (4 m,)."""
    a = np.zeros((4 * len(conditions), len(unknowns)))
    b = np.zeros(4 * len(conditions))
    col = {u: j for j, u in enumerate(unknowns)}
    for m, cond in enumerate(conditions):
        geo = geometry(cond.head_height_m)
        q = 0.5 * rho * cond.flow_speed_ms**2
        coef = known.at_yaw(cond.yaw_rad)
        for i, comp in enumerate(known.components):
            if comp.name in cond.removed:
                continue
            rows = _rows(geo, comp.name, q, balance_xz)
            for k, key in enumerate(KEYS):
                if (comp.name, key) in col:
                    a[4 * m : 4 * m + 4, col[(comp.name, key)]] = rows[:, k]
                else:
                    b[4 * m : 4 * m + 4] += rows[:, k] * coef[k][i]
    return a, b


def rank_and_condition(a: np.ndarray, rtol: float = 1e-9) -> tuple[int, float]:
    """Numerical rank and condition number of a with unit-norm columns (units removed)."""
    norms = np.linalg.norm(a, axis=0)
    s = np.linalg.svd(a / np.where(norms > 0, norms, 1.0), compute_uv=False)
    rank = int(np.sum(s > rtol * s[0]))
    return rank, float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def identify(conditions: Sequence[TunnelCondition], measured: np.ndarray,
             unknowns: Sequence[tuple[str, str]], known: CXCoefficients,
             noise_rel: float = 0.02, bounds: Any = (-np.inf, np.inf), rho: float = 1.225,
             balance_xz: Sequence[float] = (0.0, 0.0),
             geometry: Callable[[float], dict[str, Any]] = cx_geometry
             ) -> IdentificationResult:
    """Identify `unknowns` from measurements (m, 4) = (D, L, M, S) per condition.

    Raises:
        IllPosedDesign: rank below the number of unknowns or condition > MAX_CONDITION,
            with what is missing, before anything is solved.
    """
    unknowns = tuple(unknowns)
    a, b = design(conditions, unknowns, known, rho, balance_xz, geometry)
    y = np.asarray(measured, dtype=float).reshape(-1)
    scale = noise_rel * np.maximum(np.abs(y), 1e-9 * np.max(np.abs(y)))
    aw, rw = a / scale[:, None], (y - b) / scale
    rank, cond = rank_and_condition(aw)
    if rank < len(unknowns) or cond > MAX_CONDITION:
        raise IllPosedDesign(rank, len(unknowns), cond, _diagnosis(aw, unknowns))
    sol = lsq_linear(aw, rw, bounds=bounds, method="bvls")
    cov = np.linalg.inv(aw.T @ aw)
    return IdentificationResult(unknowns, sol.x, np.sqrt(np.diag(cov)), aw @ sol.x - rw,
                                rank, cond)


def _diagnosis(a: np.ndarray, unknowns: Sequence[tuple[str, str]], rtol: float = 1e-9) -> str:
    """The undetermined combinations of unknowns (null space of the scaled design)."""
    norms = np.linalg.norm(a, axis=0)
    scaled = a / np.where(norms > 0, norms, 1.0)
    _, s, vt = np.linalg.svd(scaled)
    s = np.concatenate([s, np.zeros(max(0, len(unknowns) - s.size))])
    lines = []
    for row in vt[s <= max(rtol * s[0], s[-1])][:4]:
        v = row / np.where(norms > 0, norms, 1.0)
        v = v / np.max(np.abs(v))
        terms = [f"{v[j]:+.2f} {unknowns[j][0]}.{unknowns[j][1]}" for j in np.argsort(-abs(v))
                 if abs(v[j]) > 0.05]
        lines.append(" ".join(terms))
    return ("undetermined combinations: " + " | ".join(lines) + ". Speeds alone give "
            "proportional rows; add working heights and build-up runs (components removed), "
            "or fix/merge the coefficients named")
