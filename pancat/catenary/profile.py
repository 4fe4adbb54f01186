"""Contact-wire profile deviation: synthesis, measured files, and the contact-surface offset.

The profile deviation d(x) [m] is the contact wire's static height minus its design
height. It is split at the dropper spacing: wavelengths longer than the (mean) dropper
spacing are built into the line through the dropper lengths (the form-finding targets the
design height + the long part at every dropper and support, `pancat.catenary.line`);
shorter ones cannot be (tension flattens a stress-free kink between droppers) and become
a contact-surface offset that the contact reads: `ContactSurfaceOffset` (per member, on a
uniform grid; the contact adds dz linearly interpolated at the contact x to the wire
height and its slope to dz/dx; 0 outside the grid).

Synthesis (`synthesise_profile`): spectral representation as for the wind (Shinozuka):
d(x) = sum_k sqrt(2 S(n_k) dn) cos(2 pi n_k x + phi_k) on the FFT grid n_k = k / (N dx)
with phases phi_k uniform in [0, 2 pi) from the seed, S the one-sided PSD of
`ProfileSection` [m^2/(cycle/m)]; plus span- and dropper-periodic cosines (random phases)
and deterministic harmonics.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pancat.errors import InputError

if TYPE_CHECKING:
    from pancat.catenary.imperfections import ProfileSection


@dataclass(frozen=True)
class ContactSurfaceOffset:
    """Short-wavelength offset of the contact surface, per ensemble member.

    Attributes:
        x0_m: x of the first grid point [m].
        dx_m: grid step [m] (> 0).
        dz_m: offset [m] (up positive), shape (N, m): member k's value at x0 + i dx.
    """

    x0_m: float
    dx_m: float
    dz_m: np.ndarray
    _rows: list[list[float]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        dz = np.ascontiguousarray(np.atleast_2d(np.asarray(self.dz_m, dtype=float)))
        if dz.ndim != 2 or dz.shape[1] < 2:
            raise ValueError("dz_m must have shape (N, m) with m >= 2")
        if not self.dx_m > 0.0:
            raise ValueError(f"dx_m must be > 0, got {self.dx_m}")
        object.__setattr__(self, "dz_m", dz)
        object.__setattr__(self, "_rows", [row.tolist() for row in dz])

    @property
    def n_members(self) -> int:
        return int(self.dz_m.shape[0])

    def at(self, x: float, member: int = 0) -> tuple[float, float]:
        """(offset [m], its x-derivative [-]) at x [m] for one member (scalar fast path)."""
        s = (x - self.x0_m) / self.dx_m
        i = math.floor(s)
        row = self._rows[member]
        if i < 0 or i >= len(row) - 1:
            return 0.0, 0.0
        a, b = row[i], row[i + 1]
        return a + (s - i) * (b - a), (b - a) / self.dx_m

    def evaluate(self, x: np.ndarray, member: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised `at`: x [m] shape (n,) -> (offset (n,) [m], slope (n,) [-])."""
        x = np.asarray(x, dtype=float)
        s = (x - self.x0_m) / self.dx_m
        i = np.floor(s).astype(np.int64)
        row = self.dz_m[member]
        ok = (i >= 0) & (i < row.size - 1)
        ic = np.clip(i, 0, row.size - 2)
        a, b = row[ic], row[ic + 1]
        return (np.where(ok, a + (s - ic) * (b - a), 0.0),
                np.where(ok, (b - a) / self.dx_m, 0.0))

    @staticmethod
    def stack(offsets: list[ContactSurfaceOffset | None], x0_m: float, dx_m: float,
              m: int) -> ContactSurfaceOffset | None:
        """Members' offsets on one common grid (None rows are zero); None if all are None."""
        if all(o is None for o in offsets):
            return None
        x = x0_m + dx_m * np.arange(m)
        rows = [np.zeros(m) if o is None else o.evaluate(x)[0] for o in offsets]
        return ContactSurfaceOffset(x0_m, dx_m, np.array(rows))


def psd(section: ProfileSection, n: np.ndarray) -> np.ndarray:
    """Target one-sided PSD S(n) [m^2/(cycle/m)] at wavenumbers n [cycle/m], shape like n."""
    n = np.asarray(n, dtype=float)
    lo, hi = 1.0 / section.max_wavelength_m, 1.0 / section.min_wavelength_m
    n0 = 1.0 / section.reference_wavelength_m
    inside = (n >= lo) & (n <= hi)
    safe = np.where(inside, n, n0)
    return np.where(inside, section.psd_level_m3 * (safe / n0) ** (-section.psd_exponent), 0.0)


def synthesise_profile(section: ProfileSection, length_m: float, rng: np.random.Generator,
                       span_m: float, dropper_spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    """A random profile deviation on [0, length_m] (see module docstring).

    Returns:
        (x (m,) [m] uniform with step section.grid_step_m, d (m,) [m]).
    """
    dx = section.grid_step_m
    m = int(math.ceil(length_m / dx)) + 1
    x = dx * np.arange(m)
    d = np.zeros(m)
    n_fft = 1 << int(math.ceil(math.log2(2 * m)))  # >= 2x the line: no wrap-around
    n = np.arange(n_fft // 2 + 1) / (n_fft * dx)
    phase = rng.uniform(0.0, 2.0 * math.pi, n.size)  # drawn always: same stream at any level
    if section.psd_level_m3 > 0.0:
        amp = np.sqrt(2.0 * psd(section, n) / (n_fft * dx))
        spectrum = 0.5 * n_fft * amp * np.exp(1j * phase)
        d += np.fft.irfft(spectrum, n_fft)[:m]
    for amp_m, lam in ((section.span_amplitude_m, span_m),
                       (section.dropper_amplitude_m, dropper_spacing_m)):
        phase0 = rng.uniform(0.0, 2.0 * math.pi)
        if amp_m > 0.0:
            d += amp_m * np.cos(2.0 * math.pi * x / lam + phase0)
    for h in section.harmonics:
        d += h.amplitude_m * np.cos(2.0 * math.pi * x / h.wavelength_m
                                    + math.radians(h.phase_deg))
    return x, d


def _deviation_check(d: float) -> str | None:
    return f"height deviation {d} m is absurd (> 0.2 m)" if abs(d) > 0.2 else None


def read_profile_csv(path: str | Path, length_m: float, max_gap_m: float,
                     field: str = "imperfections.profile.file",
                     columns: str = "position_m, height_deviation_m",
                     check: Callable[[float], str | None] = _deviation_check
                     ) -> tuple[np.ndarray, np.ndarray]:
    """A measured profile: CSV rows ``position_m, height_deviation_m`` (one header line).

    Args:
        columns: the column names, for messages; check: value -> error text or None.

    Raises:
        InputError: missing file, a non-numeric cell (line and column named), fewer than
            two rows, non-increasing positions, a gap wider than `max_gap_m`, a position
            outside the line [0, length_m], or a value failing `check`.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), field, "profile file not found")
    xs: list[float] = []
    ds: list[float] = []
    with path.open(newline="") as fh:
        for lineno, row in enumerate(csv.reader(fh), start=1):
            if not row or (lineno == 1 and not _numeric(row[0])):
                continue  # header or blank line
            if len(row) != 2:
                raise InputError(str(path), f"line {lineno}", f"expected 2 columns "
                                 f"({columns}), got {len(row)}")
            vals = []
            for col, cell in enumerate(row, start=1):
                if not _numeric(cell):
                    raise InputError(str(path), f"line {lineno}, column {col}",
                                     f"not a number: {cell.strip()!r}")
                vals.append(float(cell))
            x, d = vals
            if xs and not x > xs[-1]:
                raise InputError(str(path), f"line {lineno}, column 1",
                                 f"positions must increase ({x} after {xs[-1]})")
            if xs and x - xs[-1] > max_gap_m:
                raise InputError(str(path), f"line {lineno}, column 1",
                                 f"gap of {x - xs[-1]:.3f} m after x = {xs[-1]} m is wider "
                                 f"than max_gap_m = {max_gap_m} m")
            if not -1e-9 <= x <= length_m + 1e-9:
                raise InputError(str(path), f"line {lineno}, column 1",
                                 f"position {x} m is beyond the line [0, {length_m:g}] m")
            bad = check(d)
            if bad:
                raise InputError(str(path), f"line {lineno}, column 2", bad)
            xs.append(x)
            ds.append(d)
    if len(xs) < 2:
        raise InputError(str(path), field, "a profile needs at least two rows")
    return np.array(xs), np.array(ds)


def _numeric(cell: str) -> bool:
    try:
        return math.isfinite(float(cell))
    except ValueError:
        return False


def resample(x: np.ndarray, d: np.ndarray, length_m: float, dx: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """A measured profile on the uniform grid [0, length_m] step dx (0 outside its range)."""
    m = int(math.ceil(length_m / dx)) + 1
    grid = dx * np.arange(m)
    return grid, np.interp(grid, x, d, left=0.0, right=0.0)


def split_profile(d: np.ndarray, dx: float, cutoff_wavelength_m: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(long, short) parts of a uniform profile: wavelengths above/below the cut-off [m].

    An ideal (FFT) filter on the profile padded to twice its length with zeros.
    """
    m = d.size
    n_fft = 1 << int(math.ceil(math.log2(2 * m)))
    spec = np.fft.rfft(d, n_fft)
    n = np.fft.rfftfreq(n_fft, dx)
    spec[n > 1.0 / cutoff_wavelength_m] = 0.0
    long = np.fft.irfft(spec, n_fft)[:m]
    return long, d - long
