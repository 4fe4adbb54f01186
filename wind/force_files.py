"""Nonlinear force data files of the pantograph components (Figures 8-10, Table 4).

File format (text, one file per component, e.g. `Wind_Lower_Arm.DAT`)::

    # pancat wind force file 1
    # component = lower_arm
    # body = lower_arm
    # frame = inertial: x along the track, y left, z up; force at the centre of mass,
    #         moment = transport moment plus couple about the centre of mass
    # columns: t_s Fx_N Fy_N Fz_N Mx_Nm My_Nm Mz_Nm
    0.000   -512.1  0.0  31.7  0.0  -2.3  0.0
    ...

Lines starting with '#' are comments; `# key = value` comment lines before the data are
metadata (component, body). Each data line holds exactly 7 numbers separated by blanks:
time [s] (strictly increasing, any spacing), force [N] and moment [N m] in the inertial
frame. A wrong column count, a non-number or a time that does not increase fails with
WindInputError naming the file, the line and the field.

Pre-processing (`refine`): each column is interpolated with a shape-preserving spline and
sampled on a constant step. The spline is PCHIP (Fritsch-Carlson monotone piecewise cubic
Hermite): it keeps monotone stretches monotone and sets a zero slope at every local
extremum of the data, so it never overshoots. It is C1, not C2: the paper asks for C2
shape-preserving splines; a cubic cannot be both C2 and guaranteed monotone/overshoot-free
in general, and the guarantees matter more for forces (a C2 cubic spline overshoots next to
steps). Akima/makima are C1 too and give no monotonicity guarantee. At run time the refined
table is interpolated linearly (`ForceTable`), in O(1) per step with no temporaries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from wind.errors import WindInputError

COLUMNS = ("t_s", "Fx_N", "Fy_N", "Fz_N", "Mx_Nm", "My_Nm", "Mz_Nm")
TABLE4_FILES = {"lower_arm": "Wind_Lower_Arm.DAT", "top_arm": "Wind_Top_Arm.DAT",
                "pan_head": "Wind_Pan_Head.DAT", "low_lever": "Wind_Low_Lever.DAT",
                "knee_joint": "Wind_Knee_Joint.DAT"}


@dataclass(frozen=True)
class ForceHistory:
    """Force and moment of one component at given instants.

    Attributes:
        component: component name (e.g. "lower_arm").
        body: MuJoCo body the wrench is applied to.
        t_s: instants [s], shape (n,), strictly increasing.
        force_N: inertial-frame force at the body's centre of mass [N], shape (n, 3).
        moment_Nm: inertial-frame moment about the centre of mass [N m], shape (n, 3).
    """

    component: str
    body: str
    t_s: np.ndarray
    force_N: np.ndarray
    moment_Nm: np.ndarray

    @property
    def values(self) -> np.ndarray:
        """Force and moment side by side, shape (n, 6)."""
        return np.hstack([self.force_N, self.moment_Nm])


def write_force_file(path: str | Path, history: ForceHistory) -> None:
    """Write `history` in the documented format (17 significant digits: exact round trip)."""
    lines = ["# pancat wind force file 1", f"# component = {history.component}",
             f"# body = {history.body}",
             "# frame = inertial: x along the track, y left, z up; force at the centre of mass,",
             "#         moment = transport moment plus couple about the centre of mass",
             "# columns: " + " ".join(COLUMNS)]
    data = np.column_stack([history.t_s, history.values])
    lines += [" ".join(f"{v:.17g}" for v in row) for row in data]
    Path(path).write_text("\n".join(lines) + "\n")


def read_force_file(path: str | Path) -> ForceHistory:
    """Read and check a force file (see the module doc for the format and the errors)."""
    path = Path(path)
    src = str(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise WindInputError(src, None, f"cannot read force file: {exc.strerror}") from None
    meta: dict[str, str] = {}
    rows: list[tuple[int, list[float]]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            body = stripped.lstrip("#").strip()
            if "=" in body and not rows:
                key, _, value = body.partition("=")
                meta.setdefault(key.strip(), value.strip())
            continue
        rows.append(_data_row(src, number, stripped, rows[-1][1][0] if rows else None))
    if len(rows) < 2:
        raise WindInputError(src, None, "needs at least 2 data lines")
    data = np.array([r[1] for r in rows])
    name = meta.get("component", path.stem)
    return ForceHistory(name, meta.get("body", ""), data[:, 0], data[:, 1:4], data[:, 4:7])


def _data_row(src: str, number: int, line: str, t_prev: float | None
              ) -> tuple[int, list[float]]:
    fields = line.split()
    if len(fields) != len(COLUMNS):
        raise WindInputError(src, f"line {number}", f"expected {len(COLUMNS)} columns "
                             f"({' '.join(COLUMNS)}), got {len(fields)}")
    values = []
    for name, text in zip(COLUMNS, fields, strict=True):
        try:
            value = float(text)
        except ValueError:
            raise WindInputError(src, f"line {number}: {name}", f"not a number: {text!r}") from None
        if not math.isfinite(value):
            raise WindInputError(src, f"line {number}: {name}", f"not finite: {text!r}")
        values.append(value)
    if t_prev is not None and not values[0] > t_prev:
        raise WindInputError(src, f"line {number}: t_s", f"time must increase: {values[0]!r} "
                             f"after {t_prev!r}")
    return number, values


def shape_preserving_spline(history: ForceHistory) -> PchipInterpolator:
    """PCHIP through the data of all six columns (callable t [s] -> (.., 6))."""
    return PchipInterpolator(history.t_s, history.values, axis=0, extrapolate=False)


def refine(history: ForceHistory, time_step_s: float) -> ForceHistory:
    """Constant-step table of the shape-preserving spline from the first to the last instant.

    Args:
        time_step_s: table step [s] (about the integration step, Fig. 10c), > 0.
    """
    if not time_step_s > 0:
        raise WindInputError(history.component, "time_step_s", "must be > 0")
    t0, t1 = float(history.t_s[0]), float(history.t_s[-1])
    n = int(math.floor((t1 - t0) / time_step_s + 1e-9)) + 1
    grid = t0 + time_step_s * np.arange(n)
    values = shape_preserving_spline(history)(grid)
    return ForceHistory(history.component, history.body, grid, values[:, :3], values[:, 3:])


class ForceTable:
    """Run-time linear interpolation of refined, constant-step tables of several components.

    Args:
        histories: refined histories sharing the first instant and the step [s].
    """

    def __init__(self, histories: list[ForceHistory]):
        first = histories[0]
        self.components = tuple(h.component for h in histories)
        self.bodies = tuple(h.body for h in histories)
        self.t0 = float(first.t_s[0])
        self.dt = float(first.t_s[1] - first.t_s[0])
        n = min(h.t_s.size for h in histories)
        for h in histories:
            steps = np.diff(h.t_s)
            if h.t_s[0] != self.t0 or np.max(np.abs(steps - self.dt)) > 1e-9 * self.dt:
                raise WindInputError(h.component, "t_s", "tables must share start and step")
        self.table = np.ascontiguousarray(np.stack([h.values[:n] for h in histories], axis=1))
        self.t_end = self.t0 + self.dt * (n - 1)
        self._delta = np.empty(self.table.shape[1:])

    def __call__(self, t_s: float, out: np.ndarray) -> np.ndarray:
        """Write the (n_c, 6) force and moment at time t_s [s] into out; clamps outside."""
        s = (t_s - self.t0) / self.dt
        last = self.table.shape[0] - 1
        i = min(max(int(math.floor(s)), 0), max(last - 1, 0))
        theta = min(max(s - i, 0.0), 1.0) if last > 0 else 0.0
        if last == 0:
            out[:] = self.table[0]
            return out
        np.subtract(self.table[i + 1], self.table[i], out=self._delta)
        np.multiply(self._delta, theta, out=self._delta)
        np.add(self.table[i], self._delta, out=out)
        return out


def preprocess_directory(source_dir: str | Path, target_dir: str | Path,
                         time_step_s: float) -> list[Path]:
    """Refine every Table 4 file found in source_dir into target_dir (same names)."""
    source_dir, target_dir = Path(source_dir), Path(target_dir)
    target_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in TABLE4_FILES.values():
        if (source_dir / name).is_file():
            refined = refine(read_force_file(source_dir / name), time_step_s)
            write_force_file(target_dir / name, refined)
            written.append(target_dir / name)
    return written
