"""Envelope figure: each criterion's margin over train speed × wind speed, limit contour.

One figure per (turbulence, direction) slice, one panel per criterion: the aggregated
margin coloured (green passes, red fails, symmetric about 0), the zero contour (the
criterion's limit) where the grid is at least 2 × 2, markers at the grid points (o
passed, x failed, ? unknown), and in every panel the interpolated highest allowed
speed per wind speed (all criteria) as a dashed black line, or a '>' at the grid's last
speed where the limit lies beyond the grid. matplotlib is imported here only (Agg canvas).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pancat.sweep.criteria import Criterion
from pancat.sweep.envelope import PointResult


def import_meanwhile() -> threading.Thread:
    """Import matplotlib's figure and Agg canvas in a background thread (started), so
    that a sweep's client, idle while its workers compute, has them when it draws the
    envelope (a second of imports otherwise added to the sweep's end). An import that
    fails here fails again, and is reported, where the figure is drawn."""
    def run() -> None:
        try:
            import matplotlib.backends.backend_agg  # noqa: F401
            import matplotlib.figure  # noqa: F401
        except Exception:  # noqa: BLE001, S110 - reported by plot_envelope's own import
            pass

    thread = threading.Thread(target=run, name="pancat-import-matplotlib", daemon=True)
    thread.start()
    return thread


def margin_grid(points: Sequence[PointResult], name: str
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speeds (n_v,) [km/h], wind speeds (n_u,) [m/s] and margins (n_u, n_v) (NaN: none)."""
    v = np.array(sorted({p.point[0] for p in points}))
    u = np.array(sorted({p.point[1] for p in points}))
    m = np.full((u.size, v.size), np.nan)
    for p in points:
        m[np.searchsorted(u, p.point[1]), np.searchsorted(v, p.point[0])] = p.margins[name]
    return v, u, m


def plot_envelope(points: Sequence[PointResult], criteria: Sequence[Criterion],
                  speed_limits: Sequence[dict], path: str | Path, title: str = "",
                  wind_alarms: Sequence[dict] = ()) -> Path:
    """Write the envelope figure of one slice (`envelope_figure`) to `path` (PNG)."""
    fig = envelope_figure(points, criteria, speed_limits, title, wind_alarms)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def envelope_figure(points: Sequence[PointResult], criteria: Sequence[Criterion],
                    speed_limits: Sequence[dict], title: str = "",
                    wind_alarms: Sequence[dict] = ()):
    """The envelope figure of one slice (see module docstring): a matplotlib `Figure`
    on an Agg canvas.

    The first panel is the envelope itself: allowed (green), not allowed (red) and
    unknown (grey) grid points, the speed limit per wind speed (dashed) and the wind
    alarm speed per train speed (solid, dots); then one panel per criterion, three a row.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(criteria) + 1
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    top = _TITLE_IN if title else 0.0
    fig = Figure(figsize=(_CELL_IN[0] * ncol, _CELL_IN[1] * nrow + top))
    FigureCanvasAgg(fig)
    cells = [_cell_axes(fig, k // ncol, k % ncol, top, bar=k > 0) for k in range(n)]
    _envelope_panel(cells[0][0], points, speed_limits, wind_alarms)
    for (ax, cax), crit in zip(cells[1:], criteria, strict=True):
        _panel(ax, cax, points, crit, speed_limits)
    if title:
        fig.suptitle(title, y=1.0 - 0.5 * top / fig.get_figheight(), va="center")
    return fig


_CELL_IN = (4.2, 3.4)
"""Size of one panel's cell [in]: axes, colour bar and labels."""
_TITLE_IN = 0.35
"""Height of the title band above the cells [in]."""
_MARGINS_IN = {"left": 0.72, "right": 1.12, "bottom": 0.55, "top": 0.32, "bar": 0.16,
               "gap": 0.1}
"""A cell's margins around its axes [in]: tick labels and axis label on the left and at
the bottom, the title on top, the colour bar (width "bar", "gap" from the axes) and its
labels on the right. Fixed, so the figure is drawn once (a layout engine measured every
text and drew it twice: 2 of a sweep report's 3 s)."""


def _cell_axes(fig, row: int, col: int, top_in: float, bar: bool = True):
    """The axes of cell (row, col) and its colour bar's (None: `bar` False), placed in
    figure coordinates."""
    w_fig, h_fig = fig.get_figwidth(), fig.get_figheight()
    m = _MARGINS_IN
    x0 = col * _CELL_IN[0] + m["left"]
    y0 = h_fig - top_in - (row + 1) * _CELL_IN[1] + m["bottom"]
    w = _CELL_IN[0] - m["left"] - m["right"]
    h = _CELL_IN[1] - m["bottom"] - m["top"]
    ax = fig.add_axes((x0 / w_fig, y0 / h_fig, w / w_fig, h / h_fig))
    if not bar:
        return ax, None
    cax = fig.add_axes(((x0 + w + m["gap"]) / w_fig, y0 / h_fig, m["bar"] / w_fig,
                        h / h_fig))
    return ax, cax


def _panel(ax, cax, points, crit: Criterion, speed_limits) -> None:
    v, u, m = margin_grid(points, crit.name)
    finite = m[np.isfinite(m)]
    span = float(np.abs(finite).max()) if finite.size and np.abs(finite).max() > 0 else 1.0
    mesh = ax.pcolormesh(v, u, np.ma.masked_invalid(m), shading="nearest", cmap="RdYlGn",
                         vmin=-span, vmax=span)
    ax.figure.colorbar(mesh, cax=cax, label=f"margin [{crit.unit}]")
    if v.size >= 2 and u.size >= 2 and finite.size and finite.min() < 0 < finite.max():
        ax.contour(v, u, np.ma.masked_invalid(m), levels=[0.0], colors="k", linewidths=1.5)
    for p in points:
        ok = p.passed[crit.name]
        marker = "?" if ok is None else ("o" if ok else "x")
        ax.annotate(marker, (p.point[0], p.point[1]), ha="center", va="center", fontsize=9)
    _envelope_line(ax, speed_limits)
    ax.set_xlabel("train speed [km/h]")
    ax.set_ylabel("wind speed [m/s]")
    ax.set_title(f"{crit.name}: {crit.label}", fontsize=9)


def _envelope_panel(ax, points, speed_limits, wind_alarms) -> None:
    colour = {True: "tab:green", False: "tab:red", None: "0.6"}
    for p in points:
        ax.scatter([p.point[0]], [p.point[1]], s=120, marker="s", color=colour[p.allowed])
    rows = sorted((r for r in wind_alarms if math.isfinite(r["limit_wind_speed_ms"])),
                  key=lambda r: r["speed_kmh"])
    if rows:
        ax.plot([r["speed_kmh"] for r in rows], [r["limit_wind_speed_ms"] for r in rows],
                "k-", marker=".", lw=1.2, label="wind alarm speed")
    _envelope_line(ax, speed_limits)
    ax.set_xlabel("train speed [km/h]")
    ax.set_ylabel("wind speed [m/s]")
    ax.set_title("envelope: green allowed, red not, grey unknown", fontsize=9)


def _envelope_line(ax, speed_limits) -> None:
    """Interpolated speed limit per wind speed (dashed); '>' where it lies beyond the grid."""
    rows = sorted((r for r in speed_limits if math.isfinite(r["limit_speed_kmh"])),
                  key=lambda r: r["wind_speed_ms"])
    inside = [r for r in rows if not r["beyond_grid"]]
    if inside:
        ax.plot([r["limit_speed_kmh"] for r in inside], [r["wind_speed_ms"] for r in inside],
                "k--", lw=1.0, marker="|", ms=8)
    beyond = [r for r in rows if r["beyond_grid"]]
    if beyond:
        ax.plot([r["limit_speed_kmh"] for r in beyond], [r["wind_speed_ms"] for r in beyond],
                "k>", ms=5, ls="none")
