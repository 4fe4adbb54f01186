"""Figures of a catenary's design state and elasticity (matplotlib, imported lazily).

Uses `matplotlib.figure.Figure` directly (no pyplot, no display needed):

    fig = elasticity_figure(elasticity_curve(model)); fig.savefig("elasticity.png")
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pancat.catenary import assembly as asm
from pancat.catenary.indicators import ElasticityCurve
from pancat.catenary.model import CatenaryModel

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def elasticity_figure(curve: ElasticityCurve, title: str = "") -> Figure:
    """Elasticity [mm/N] along the span, with mid-span, support and non-uniformity."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 3.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(curve.x - curve.x[0], 1e3 * curve.elasticity_m_per_N, "o-", ms=3)
    ax.set_xlabel("distance from support [m]")
    ax.set_ylabel(f"uplift / force [mm/N] (F = {curve.force_N:.0f} N)")
    ax.set_title(title or f"mid-span {1e3 * curve.mid_span_m_per_N:.3f} mm/N, support "
                 f"{1e3 * curve.support_m_per_N:.3f} mm/N, non-uniformity "
                 f"{100 * curve.nonuniformity:.0f} %")
    ax.grid(True, alpha=0.3)
    return fig


def design_state_figure(model: CatenaryModel, span: int | None = None) -> Figure:
    """Heights of both wires with the droppers (top) and the stagger in plan (bottom)."""
    from matplotlib.figure import Figure

    geom = model.geometry
    n_spans = geom.support_x.size - 1
    span = n_spans // 2 if span is None else span
    a, b = geom.support_x[span], geom.support_x[min(span + 2, n_spans)]
    st = np.nonzero((geom.station_x >= a) & (geom.station_x <= b))[0]
    x = geom.station_x[st]
    fig = Figure(figsize=(8, 5), layout="constrained")
    top, plan = fig.subplots(2, 1, sharex=True)
    zc = model.vertical.design_full[asm.full_dof(st, 0)]
    zm = model.vertical.design_full[asm.full_dof(st, 1)]
    top.plot(x, zc, label="contact wire")
    top.plot(x, zm, label="messenger")
    d = (geom.dropper_x >= a) & (geom.dropper_x <= b)
    dz_top = np.interp(geom.dropper_x[d], x, zm)
    top.vlines(geom.dropper_x[d], geom.contact_dropper_z[d], dz_top, colors="0.5", lw=0.8,
               label="droppers")
    top.set_ylabel("height [m]")
    top.legend(loc="center right")
    plan.plot(x, model.lateral_design_full[asm.full_dof(st, 0)], label="contact wire")
    plan.plot(x, model.lateral_design_full[asm.full_dof(st, 1)], "--", label="messenger")
    plan.set_xlabel("x [m]")
    plan.set_ylabel("lateral y [m]")
    plan.legend(loc="center right")
    for ax in (top, plan):
        ax.grid(True, alpha=0.3)
    return fig
