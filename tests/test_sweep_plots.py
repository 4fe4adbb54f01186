"""The envelope figure's fixed layout: every panel's labels inside its cell, no overlap."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pancat.sweep.criteria import CRITERIA, criteria_from_table
from pancat.sweep.envelope import PointResult
from pancat.sweep.plots import envelope_figure, plot_envelope


def _points(criteria, speeds=(200.0, 250.0, 300.0, 350.0), winds=(0.0, 10.0, 20.0, 30.0)):
    """A grid whose margins change sign (contours), one point unknown."""
    pts = []
    for i, (v, u) in enumerate(itertools.product(speeds, winds)):
        margins = {c.name: 1e3 * (0.5 - (v - 200.0) / 300.0 - u / 60.0) for c in criteria}
        passed = {c.name: bool(margins[c.name] > 0) for c in criteria}
        if i == 5:
            margins = {c.name: float("nan") for c in criteria}
            passed = {c.name: None for c in criteria}
        allowed = None if i == 5 else all(passed.values())
        pts.append(PointResult((v, u, 0.15, 90.0), margins, passed, allowed, 1, 0, 0, ()))
    return pts


def _limits(winds=(0.0, 10.0, 20.0, 30.0)):
    return [{"wind_speed_ms": u, "limit_speed_kmh": 350.0 - 8.0 * u, "beyond_grid": u == 0.0,
             "turbulence_u": 0.15, "direction_deg": 90.0} for u in winds]


@pytest.mark.parametrize("names", [None, ("std_ratio",), tuple(CRITERIA)])
def test_every_panel_keeps_its_labels_inside_its_own_cell(names, tmp_path):
    table = None if names is None else {n: {} for n in names}
    criteria = criteria_from_table(table, source="test")
    fig = envelope_figure(_points(criteria), criteria, _limits(), "a long sweep title "
                          "(turbulence 0.15, direction 90°)")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    page = fig.bbox
    boxes = []
    # the panels in drawing order: axes, then its colour bar (none for the first)
    axes = fig.axes
    panels = [[axes[0]]] + [[axes[k], axes[k + 1]] for k in range(1, len(axes), 2)]
    assert len(panels) == len(criteria) + 1
    for panel in panels:
        extents = np.array([a.get_tightbbox(renderer).extents for a in panel])
        box = (extents[:, 0].min(), extents[:, 1].min(), extents[:, 2].max(),
               extents[:, 3].max())
        assert page.x0 - 0.5 <= box[0] and box[2] <= page.x1 + 0.5
        assert page.y0 - 0.5 <= box[1] and box[3] <= page.y1 + 0.5
        boxes.append(box)
    for a, b in itertools.combinations(boxes, 2):  # no two panels' texts overlap
        overlap_x = min(a[2], b[2]) - max(a[0], b[0])
        overlap_y = min(a[3], b[3]) - max(a[1], b[1])
        assert overlap_x <= 0 or overlap_y <= 0
    title = fig.texts[0].get_window_extent(renderer)
    assert title.y0 >= max(b[3] for b in boxes) - 0.5 and title.y1 <= page.y1 + 0.5
    path = plot_envelope(_points(criteria), criteria, _limits(), tmp_path / "e.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
