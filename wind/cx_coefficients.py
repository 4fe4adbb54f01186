"""Pressure-coefficient tables of the CX pantograph components, and their file format.

The file (TOML; default `wind/data/cx_coefficients.toml`) holds one yaw grid and, per
component, the tables (C_D A) [m^2], (C_L A) [m^2], (C_M A h) [m^3] over it, the body the
load goes to (MuJoCo CX body names: base, lower_arm, top_arm, lower_link, top_link,
stabilisation_arm, strip), the application point in that body's frame [m] (the paper's
frame: centre of mass, principal axes), the Table 4 data file name, whether the paper
identified it (Section 2.2) and where the numbers come from. Between grid points the
coefficients are interpolated linearly in |yaw|.

Mapping of Table 4's five loads (the file says the same per component):
    lower arm  -> lower_arm, CoM              (identified in 2.2: lower arm)
    top arm    -> top_arm, CoM                (identified: upper arm)
    knee joint -> lower_arm at (0.82, 0, 0)   (identified: knee)
    low lever  -> base at (-0.2, 0, 0.132)    (2.2's secondary lever, CFD, drag and lift
                  only; on the prescribed base the force does nothing to the dynamics;
                  it counts in the balance's totals)
    pan head   -> stabilisation_arm, CoM      (not among 2.2's identified elements; the
                  strip gets no separate load, as in Table 4)
plus fixed_frame -> base (2.2's "fixed frame", no Table 4 file: the balance sees it).
"""

from __future__ import annotations

import bisect
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wind.errors import WindInputError

DEFAULT_FILE = Path(__file__).parent / "data" / "cx_coefficients.toml"
BODY_NAMES = ("base", "lower_arm", "top_arm", "lower_link", "top_link", "stabilisation_arm",
              "strip")
_COMPONENT_KEYS = {"name": str, "table4_load": str, "data_file": str, "body": str,
                   "point_body_m": list, "identified": bool, "source": str,
                   "cd_area_m2": list, "cl_area_m2": list, "cm_area_height_m3": list}


@dataclass(frozen=True)
class AeroComponent:
    """One loaded component: tables over the yaw grid and where the load goes.

    Attributes:
        name: component name, e.g. "lower_arm".
        table4_load: Table 4 label ("" if none).
        data_file: Table 4 force file name ("" if none).
        body: MuJoCo body name (BODY_NAMES).
        point_body_m: application point in the body frame [m], shape (3,).
        identified: True if Section 2.2 identified it (the identification's unknowns).
        source: provenance of the numbers.
        cd_area_m2, cl_area_m2, cm_area_height_m3: tables, shape (n_yaw,).
    """

    name: str
    table4_load: str
    data_file: str
    body: str
    point_body_m: np.ndarray
    identified: bool
    source: str
    cd_area_m2: np.ndarray
    cl_area_m2: np.ndarray
    cm_area_height_m3: np.ndarray


@dataclass(frozen=True)
class CXCoefficients:
    """All components on one yaw grid yaw_rad (n_yaw,), increasing from 0 to <= pi."""

    yaw_rad: np.ndarray
    components: tuple[AeroComponent, ...]
    source: str = ""
    _table: np.ndarray = field(init=False, repr=False, compare=False)  # (n_yaw, 3, n_c)
    _grid: list[float] = field(init=False, repr=False, compare=False)  # yaw_rad as floats

    def __post_init__(self) -> None:
        stack = np.array([[getattr(c, key) for c in self.components]
                          for key in ("cd_area_m2", "cl_area_m2", "cm_area_height_m3")])
        object.__setattr__(self, "_table", np.ascontiguousarray(np.moveaxis(stack, 2, 0)))
        object.__setattr__(self, "_grid", [float(v) for v in self.yaw_rad])

    def at_yaw(self, yaw_rad: float, out: np.ndarray | None = None) -> np.ndarray:
        """(C_D A, C_L A, C_M A h) of every component at |yaw| [rad], linear in yaw.

        Args:
            out: optional (3, n_c) output (no allocation).

        Returns:
            array (3, n_c): rows C_D A [m^2], C_L A [m^2], C_M A h [m^3]; clamped to the grid.
        """
        grid, table = self._grid, self._table
        y = min(abs(yaw_rad), grid[-1])
        i = min(max(bisect.bisect_right(grid, y) - 1, 0), len(grid) - 2)
        theta = (y - grid[i]) / (grid[i + 1] - grid[i])
        out = np.empty(table.shape[1:]) if out is None else out
        np.subtract(table[i + 1], table[i], out=out)
        out *= theta
        out += table[i]
        return out

    def at_yaws(self, yaw_rad: np.ndarray) -> np.ndarray:
        """`at_yaw` of many yaws at once [rad], (n,): array (n, 3, n_c), the same values."""
        grid, table = np.asarray(self._grid, dtype=float), self._table
        y = np.minimum(np.abs(np.asarray(yaw_rad, dtype=float)), grid[-1])
        i = np.clip(np.searchsorted(grid, y, side="right") - 1, 0, grid.size - 2)
        theta = (y - grid[i]) / (grid[i + 1] - grid[i])
        out = table[i + 1] - table[i]
        out *= theta[:, None, None]
        out += table[i]
        return np.asarray(out)

    def index(self, name: str) -> int:
        """Position of component `name` in `components`."""
        return [c.name for c in self.components].index(name)


def load_cx_coefficients(path: str | Path | None = None) -> CXCoefficients:
    """Read a coefficient file (default: the packaged, documented CX defaults)."""
    path = Path(path) if path is not None else DEFAULT_FILE
    src = str(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise WindInputError(src, None, f"cannot read coefficient file: {exc}") from None
    yaw = data.get("yaw_deg")
    if not isinstance(yaw, list) or len(yaw) < 2 or any(b <= a for a, b in zip(yaw, yaw[1:],
                                                                               strict=False)):
        raise WindInputError(src, "yaw_deg", "must be an increasing list of >= 2 angles")
    if yaw[0] != 0 or yaw[-1] > 180:
        raise WindInputError(src, "yaw_deg", "must start at 0 and end at <= 180 deg")
    comps = data.get("components")
    if not isinstance(comps, list) or not comps:
        raise WindInputError(src, "components", "must be a non-empty array of tables")
    parsed = tuple(_component(src, i, c, len(yaw)) for i, c in enumerate(comps))
    return CXCoefficients(np.radians(np.asarray(yaw, float)), parsed, src)


def _component(src: str, i: int, table: dict[str, Any], n_yaw: int) -> AeroComponent:
    where = f"components[{i}]"
    for key in table:
        if key not in _COMPONENT_KEYS:
            raise WindInputError(src, f"{where}.{key}", "unknown key")
    for key, kind in _COMPONENT_KEYS.items():
        if key not in table:
            raise WindInputError(src, f"{where}.{key}", "missing")
        if not isinstance(table[key], kind):
            raise WindInputError(src, f"{where}.{key}", f"must be a {kind.__name__}")
    if table["body"] not in BODY_NAMES:
        raise WindInputError(src, f"{where}.body", f"must be one of {list(BODY_NAMES)}")
    arrays = {}
    for key in ("point_body_m", "cd_area_m2", "cl_area_m2", "cm_area_height_m3"):
        values = table[key]
        size = 3 if key == "point_body_m" else n_yaw
        ok = len(values) == size and all(isinstance(v, int | float) and math.isfinite(v)
                                         for v in values)
        if not ok:
            raise WindInputError(src, f"{where}.{key}", f"must be {size} finite numbers")
        arrays[key] = np.asarray(values, dtype=float)
    return AeroComponent(table["name"], table["table4_load"], table["data_file"], table["body"],
                         arrays["point_body_m"], table["identified"], table["source"],
                         arrays["cd_area_m2"], arrays["cl_area_m2"], arrays["cm_area_height_m3"])
