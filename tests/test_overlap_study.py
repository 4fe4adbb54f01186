"""The overlap_curve study at its small size, and the overlap's scene at world x."""

from __future__ import annotations

import numpy as np

from pancat.studies import STUDIES, run_study


def test_overlap_curve_study_small(tmp_path):
    """The windy overlap and the calm curve: each runs to its end, the figures, the table
    and the windy overlap's recording (both lengths' wires drawn over time) are written."""
    assert "overlap_curve" in STUDIES
    rrd = tmp_path / "rec.rrd"
    result = run_study("overlap_curve", tmp_path, quiet=True, size="small", rerun=rrd,
                       cases=["overlap_d", "curve_a"])
    assert len(result.summaries) == 2
    for summary in result.summaries.values():
        assert summary["status"] == "ok", summary["status"]
        assert np.isfinite(summary["mean_force_N"]) and summary["mean_force_N"] > 0
    for name in ("overlap_force.png", "overlap_contact_point.png", "curve_force.png",
                 "curve_contact_point.png", "statistics.md"):
        assert (tmp_path / name).is_file(), name
    from pancat.recorders.rerun_recorder import recording_entities

    entities = recording_entities(tmp_path / "rec_overlap.rrd")
    for wire in ("contact_wire_0", "contact_wire_1", "messenger_wire_1"):
        assert entities.get(f"/world/catenary/{wire}", 0) > 0, sorted(entities)
    assert not (tmp_path / "rec_curve.rrd").exists()  # curve_d was not run


def test_overlap_scene_is_at_world_x():
    """The rerun scene draws each tension length's wires as their own strips at world x."""
    from pancat.catenary import load_catenary
    from pancat.catenary.overlap import build_overlap_model
    from pancat.coupling.overlap_loop import world_scene
    from pancat.recorders.base import SceneGeometry

    model = build_overlap_model(load_catenary("ln5_overlap"), 1.0)
    s = model.geometry.station_x
    nodes = np.column_stack([s, np.zeros_like(s), np.full_like(s, 5.08)])
    drop = np.stack([nodes[model.geometry.dropper_station]] * 2, axis=1)
    geo = world_scene(SceneGeometry(train_x_m=0.0, wires={"contact_wire": nodes},
                                    segments={"droppers": drop}), model)
    assert set(geo.wires) == {"contact_wire_0", "contact_wire_1"}
    w0, w1 = geo.wires["contact_wire_0"], geo.wires["contact_wire_1"]
    assert (w0[0, 0], w0[-1, 0]) == (0.0, 648.0)
    assert abs(w1[0, 0] - 486.0) < 1e-9 and abs(w1[-1, 0] - 1080.0) < 1e-9
    assert geo.segments["droppers"][..., 0].max() < 1080.0
