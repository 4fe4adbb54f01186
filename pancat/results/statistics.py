"""Contact-force statistics per EN 50317 / EN 50318.

Pipeline: the raw contact force of the whole run is low-pass filtered (zero-phase), then
statistics are taken over an analysis window chosen by the pantograph's position along
the line (filtering the whole record first keeps the filter's edge transients out of the
window).

Filter convention (the one EN 50318 validation results are quoted with, "4th-order
Butterworth at 20 Hz, zero-phase"): a digital Butterworth low-pass of order N (default 4)
with cut-off fc (default 20 Hz) is designed (`scipy.signal.butter`, bilinear transform with
pre-warping, second-order sections) and applied forward and backward
(`scipy.signal.sosfiltfilt`); on the compiled path the same design and application by
`pancat.results.butterworth` (equal to roundoff, without scipy.signal's import). The
result has zero phase and the magnitude response of the N-th order filter squared,

    |H(f)|² = 1 / (1 + (tan(π f / fs) / tan(π fc / fs))^(2N)),

i.e. a total order 2N (8 by default: −160 dB/decade) and a gain of 1/2 (−6 dB), not
−3 dB, at fc. `order` is the order of the designed filter, applied in each pass. Setting
`zero_phase=False` applies it once, causally (for comparisons only).

Loss of contact: the percentage of the window's *time* during which the *raw* (unfiltered)
force is <= `loss_threshold_N` (default 0 N: the contact laws return exactly 0 when the
strip separates). Filtering would hide short separations, so the raw force is used.

σ is the population standard deviation (ddof = 0) of the filtered force in the window.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from pancat.errors import InputError
from pancat.kernels import kernel_path
from pancat.results import butterworth
from pancat.strict import checks, positive

EN50318_CUTOFF_HZ = 20.0
"""Upper frequency of the contact-force band of EN 50317/50318 [Hz]."""
EN50318_FILTER_ORDER = 4
"""Order of the Butterworth filter of the EN 50318 validation (docs/sources/en50318.md)."""
PAPER_SKIP_M = 300.0
"""Pombo et al. 2009 discard the first 300 m of a run (pantograph raising transient)."""

_UNIFORM_RTOL = 1e-6


@dataclass(frozen=True)
class FilterSpec:
    """Zero-phase Butterworth low-pass (see the module docstring for the convention).

    Args:
        cutoff_hz: cut-off frequency fc [Hz] (where one pass has gain 1/√2).
        order: order N of the designed filter, applied in each pass [-].
        zero_phase: forward–backward (True, default) or a single causal pass.
    """

    cutoff_hz: float = field(default=EN50318_CUTOFF_HZ, metadata=checks(positive))
    order: int = field(default=EN50318_FILTER_ORDER, metadata=checks(positive))
    zero_phase: bool = True

    @property
    def total_order(self) -> int:
        """Order of the overall magnitude response [-]: 2N zero-phase, N causal."""
        return 2 * self.order if self.zero_phase else self.order

    def gain(self, f_hz: np.ndarray, fs_hz: float) -> np.ndarray:
        """Theoretical magnitude |H| of the applied filter at f [Hz] for sampling fs [Hz]."""
        ratio = np.tan(np.pi * np.asarray(f_hz, float) / fs_hz) / math.tan(
            math.pi * self.cutoff_hz / fs_hz
        )
        one_pass = 1.0 / np.sqrt(1.0 + ratio ** (2 * self.order))
        return one_pass**2 if self.zero_phase else one_pass


def sampling_rate(t: np.ndarray) -> float:
    """Sampling rate [Hz] of a uniformly sampled time vector t [s], shape (n,).

    Raises:
        ValueError: fewer than 2 samples, or not uniform (relative tolerance 1e-6).
    """
    t = np.asarray(t, float)
    if t.size < 2:
        raise ValueError("need at least two samples")
    dt = np.diff(t)
    mean_dt = (t[-1] - t[0]) / (t.size - 1)
    if mean_dt <= 0 or np.max(np.abs(dt - mean_dt)) > _UNIFORM_RTOL * mean_dt:
        raise ValueError("time samples must be uniform and increasing")
    return 1.0 / mean_dt


def low_pass(force_N: np.ndarray, fs_hz: float, spec: FilterSpec = FilterSpec()) -> np.ndarray:
    """Low-pass filter a force record (whole run) with `spec`.

    Args:
        force_N: raw force [N], shape (n,).
        fs_hz: sampling rate [Hz]; must exceed 2·cutoff.
        spec: the filter.

    Returns:
        Filtered force [N], shape (n,).
    """
    if spec.cutoff_hz >= fs_hz / 2:
        raise ValueError(f"cut-off {spec.cutoff_hz} Hz must be below Nyquist {fs_hz / 2} Hz")
    x = np.asarray(force_N, float)
    if kernel_path("auto") == "kernel":  # SciPy's filter, without importing scipy.signal
        sos = butterworth.lowpass_sos(spec.order, spec.cutoff_hz, fs_hz)
        return butterworth.zero_phase(sos, x) if spec.zero_phase else butterworth.causal(sos, x)
    from scipy import signal  # the reference path

    sos = signal.butter(spec.order, spec.cutoff_hz, btype="low", fs=fs_hz, output="sos")
    return signal.sosfiltfilt(sos, x) if spec.zero_phase else signal.sosfilt(sos, x)


@dataclass(frozen=True)
class AnalysisWindow:
    """Section of the line the statistics are taken over, by pantograph position.

    Args:
        start_m, end_m: positions along the line [m], start < end (end may be inf).
    """

    start_m: float
    end_m: float = math.inf

    def cross_check(self) -> list[tuple[str, str]]:
        """Cross-field check used by `pancat.strict.from_mapping`."""
        if self.start_m < self.end_m:
            return []
        return [("end_m", f"must be above start_m ({self.start_m} m), got {self.end_m} m")]

    @classmethod
    def spans(cls, first: int, last: int, span_length_m: float, origin_m: float = 0.0):
        """Spans `first`..`last` (1-based, inclusive) of equal length [m] from origin [m].

        EN 50318:2002 (10 spans of 60 m, first support at 0): spans(5, 6, 60.0) = [240, 360].
        """
        if not 1 <= first <= last:
            raise InputError(None, "analysis_window", f"bad span range {first}..{last}")
        return cls(origin_m + (first - 1) * span_length_m, origin_m + last * span_length_m)

    @classmethod
    def from_supports(cls, support_x_m: np.ndarray, first: int, last: int):
        """Spans `first`..`last` (1-based) between given support positions [m], shape (m,)."""
        xs = np.asarray(support_x_m, float)
        if not 1 <= first <= last < xs.size:
            raise InputError(None, "analysis_window", f"spans {first}..{last} not in the "
                             f"{xs.size - 1} spans of the line")
        return cls(float(xs[first - 1]), float(xs[last]))

    def mask(self, x_m: np.ndarray) -> np.ndarray:
        """Boolean mask of samples whose position x [m] (shape (n,)) lies in the window.

        Raises:
            InputError: the window is not covered by the run's positions.
        """
        x = np.asarray(x_m, float)
        step = float(np.max(np.abs(np.diff(x)))) if x.size > 1 else 0.0
        lo, hi = float(x.min()), float(x.max())
        inside = lo - step <= self.start_m and (math.isinf(self.end_m) or self.end_m <= hi + step)
        if self.cross_check() or not inside or self.start_m >= hi:
            raise InputError(None, "analysis_window_m", f"window [{self.start_m}, "
                             f"{self.end_m}] m is not inside the run [{lo:.2f}, {hi:.2f}] m")
        return (x >= self.start_m) & (x <= self.end_m)

    def as_list(self, x_m: np.ndarray | None = None) -> list[float]:
        """`[start, end]` [m]; an open end is closed at the run's last position if given."""
        end = self.end_m
        if math.isinf(end) and x_m is not None:
            end = float(np.max(x_m))
        return [self.start_m, end]


def window_from_section(section, support_x_m: np.ndarray | None = None,
                        run_start_m: float = 0.0) -> AnalysisWindow:
    """The analysis window of a scenario's ``[analysis]`` table (`pancat.config`).

    `window_m` = `[start, end]` [m] wins; else `spans` = [first, last] (1-based, between
    the supports `support_x_m` [m], shape (m,)); else the run from `run_start_m` +
    `skip_m` [m] to its end.
    """
    source = getattr(section, "source", None)
    if section.window_m is not None:
        return AnalysisWindow(*section.window_m)
    if section.spans is not None:
        if support_x_m is None:
            raise InputError(source, "analysis.spans", "the catenary gives no supports")
        return AnalysisWindow.from_supports(support_x_m, *section.spans)
    return AnalysisWindow(run_start_m + section.skip_m)


def filter_from_section(section) -> FilterSpec:
    """The low-pass of a scenario's ``[analysis]`` table (`filter_hz`, `filter_order`)."""
    return FilterSpec(cutoff_hz=section.filter_hz, order=section.filter_order)


@dataclass(frozen=True)
class ContactStatistics:
    """EN 50317 statistics of one pantograph's contact force over the analysis window.

    All forces [N]; the filtered force gives mean/σ/max/min, the raw force gives the loss
    of contact.
    """

    mean_force_N: float
    std_force_N: float
    max_force_N: float
    min_force_N: float
    stat_max_N: float
    stat_min_N: float
    loss_of_contact_pct: float
    n_samples: int

    def as_dict(self) -> dict:
        return asdict(self)


def contact_statistics(
    t: np.ndarray, x_m: np.ndarray, force_raw_N: np.ndarray, window: AnalysisWindow,
    spec: FilterSpec = FilterSpec(), loss_threshold_N: float = 0.0,
) -> tuple[ContactStatistics, np.ndarray]:
    """Filter the whole record, then take the statistics over the window.

    Args:
        t: time [s], uniform, shape (n,).
        x_m: pantograph position along the line [m], shape (n,).
        force_raw_N: raw contact force [N], shape (n,).
        window: the analysis window.
        spec: the low-pass filter.
        loss_threshold_N: raw force at or below which contact counts as lost [N].

    Returns:
        (statistics, filtered force [N] of the whole record, shape (n,)).
    """
    force = np.asarray(force_raw_N, float)
    if not (force.shape == np.shape(t) == np.shape(x_m)):
        raise ValueError("t, x and force must have one shape (n,)")
    filtered = low_pass(force, sampling_rate(t), spec)
    m = window.mask(x_m)
    fw = filtered[m]
    mean, std = float(fw.mean()), float(fw.std())
    stats = ContactStatistics(
        mean_force_N=mean, std_force_N=std,
        max_force_N=float(fw.max()), min_force_N=float(fw.min()),
        stat_max_N=mean + 3.0 * std, stat_min_N=mean - 3.0 * std,
        loss_of_contact_pct=100.0 * float(np.mean(force[m] <= loss_threshold_N)),
        n_samples=int(m.sum()),
    )
    return stats, filtered


def max_support_uplift(
    uplift_m: np.ndarray, support_x_m: np.ndarray | None = None,
    window: AnalysisWindow | None = None,
) -> tuple[float, int]:
    """Largest uplift at the supports (steady arms), optionally only those in the window.

    Args:
        uplift_m: vertical displacement of each support from its static position [m],
            positive up, shape (n_t, n_supports).
        support_x_m: support positions [m], shape (n_supports,); needed with `window`.
        window: keep only supports inside it (EN 50318: supports of the analysis section).

    Returns:
        (max uplift [m], index of that support in the full array).
    """
    u = np.asarray(uplift_m, float)
    if u.ndim != 2:
        raise ValueError("uplift must have shape (n_t, n_supports)")
    idx = np.arange(u.shape[1])
    if window is not None:
        if support_x_m is None:
            raise ValueError("support_x_m is needed to select supports by window")
        xs = np.asarray(support_x_m, float)
        idx = idx[(xs >= window.start_m) & (xs <= window.end_m)]
        if idx.size == 0:
            raise InputError(None, "analysis_window_m", "no support inside the window")
    per_support = u[:, idx].max(axis=0)
    k = int(np.argmax(per_support))
    return float(per_support[k]), int(idx[k])


def max_lateral_offset(offset_m: np.ndarray, x_m: np.ndarray, window: AnalysisWindow) -> float:
    """max |y| of the contact point on the strip in the window [m].

    Args:
        offset_m: contact point's position from the strip centre [m], shape (n,).
        x_m: pantograph position [m], shape (n,).
    """
    return float(np.max(np.abs(np.asarray(offset_m, float)[window.mask(x_m)])))
