"""The shipped MJCF pantographs: compile, step cleanly, every element named, joints close."""

import re

import mujoco
import numpy as np
import pytest

from pancat.errors import InputError
from pancat.pantograph import cx_geometry as geom
from pancat.pantograph import load_pantograph
from pancat.pantograph.cx_mjcf import build_xml
from pancat.pantograph.loading import SHIPPED_MODELS, resolve_model_path
from pancat.resources import models_dir

NAMED = [
    (mujoco.mjtObj.mjOBJ_BODY, "nbody", 1),  # world (id 0) is unnamed
    (mujoco.mjtObj.mjOBJ_JOINT, "njnt", 0),
    (mujoco.mjtObj.mjOBJ_GEOM, "ngeom", 0),
    (mujoco.mjtObj.mjOBJ_SITE, "nsite", 0),
    (mujoco.mjtObj.mjOBJ_TENDON, "ntendon", 0),
    (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu", 0),
    (mujoco.mjtObj.mjOBJ_EQUALITY, "neq", 0),
    (mujoco.mjtObj.mjOBJ_KEY, "nkey", 0),
]


def _press_on_wire(panto, seconds, k=5e4):
    h = panto.working_height_m
    for _ in range(int(seconds / panto.timestep)):
        panto.step1()
        pen = panto.head_height() - (h - 1e-3)
        c = panto.data.xipos[panto.strip_id]
        panto.apply_contact_force(0.0, 0.0, -max(k * pen, 0.0), c[0], c[1], c[2])
        panto.step2()


@pytest.mark.parametrize("name", sorted(SHIPPED_MODELS))
def test_model_compiles_steps_2s_without_warnings_all_named(name):
    text = resolve_model_path(name).read_text()
    assert re.search(r'<compiler[^>]*angle="radian"', text)
    panto = load_pantograph(name)
    m = panto.model
    for obj, count, first in NAMED:
        names = [mujoco.mj_id2name(m, obj, i) for i in range(first, getattr(m, count))]
        assert all(names), f"unnamed {obj} in {name}"
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home") >= 0
    _press_on_wire(panto, 2.0)
    assert [w.number for w in panto.data.warning] == [0] * len(panto.data.warning)
    assert np.all(np.isfinite(panto.data.qpos))


def test_shipped_cx_xml_is_the_generator_output():
    """Compared by compiled quantities (masses, inertias, poses, joints, springs, loop
    closures, actuator), not bytes, and every body cites its table rows."""
    text = (models_dir() / "cx_pantograph.xml").read_text()
    built = build_xml()
    a, b = mujoco.MjModel.from_xml_string(text), mujoco.MjModel.from_xml_string(built)
    for count in ("nbody", "njnt", "nsite", "ntendon", "neq", "nu", "nkey"):
        assert getattr(a, count) == getattr(b, count), count
    for field in ("body_mass", "body_inertia", "body_pos", "body_quat", "body_ipos",
                  "body_parentid", "jnt_type", "jnt_pos", "jnt_axis", "jnt_bodyid",
                  "site_pos", "site_bodyid", "tendon_stiffness", "tendon_damping",
                  "tendon_lengthspring", "eq_type", "eq_data", "actuator_gear",
                  "key_ctrl", "numeric_data", "opt.timestep", "opt.gravity"):
        obj, _, name = field.rpartition(".")
        va = getattr(a.opt if obj else a, name)
        vb = getattr(b.opt if obj else b, name)
        np.testing.assert_allclose(va, vb, rtol=1e-12, atol=1e-12, err_msg=field)
    for name in geom.BODY_ORDER:  # a comment per body citing its Table 1 row
        k = geom.BODY_ORDER.index(name) + 1
        assert f"<!-- {name}: Pombo et al. 2009 Table 1 row {k} " in text, name


def test_cx_reconstruction_closes_and_stays_near_table1():
    alpha = geom.table1_alpha()
    poses = geom.assemble_planar(alpha)
    assert max(geom.joint_residuals(poses).values()) < 1e-12
    for name, (_, _, (x, z), theta) in geom.TABLE1.items():
        p = poses[name]
        assert np.hypot(p.x - x, p.z - z) < 0.03, name  # Table 1 printed to 1 cm
        assert abs(p.theta - theta) < np.radians(2.5), name
    panto = load_pantograph("cx")
    mujoco.mj_resetDataKeyframe(panto.model, panto.data, 0)
    mujoco.mj_kinematics(panto.model, panto.data)
    assert panto.loop_residual() < 1e-9  # home keyframe: every joint's points coincide


def test_equilibrium_rest_lengths_recover_table3_raising_spring():
    """L0 recomputed for equilibrium (Pombo Sec. 3.4) lands near the printed 1.51 m."""
    panto = load_pantograph("cx")
    rest = dict(zip(geom.TABLE3_SPRINGS, panto.model.tendon_lengthspring[:, 0], strict=True))
    assert rest["raising_spring"] == pytest.approx(geom.TABLE3_L0_PRINTED["raising_spring"],
                                                   rel=0.01)
    assert rest["head_spring_longitudinal"] == pytest.approx(0.10, abs=0.005)


def test_knee_trailing_is_the_mirror_about_the_base():
    lead, trail = load_pantograph("cx"), load_pantograph("cx", orientation="knee_trailing")
    assert trail.head_height() == pytest.approx(lead.head_height(), abs=1e-9)
    for b in range(1, lead.model.nbody):
        xl, xt = lead.data.xipos[b], trail.data.xipos[b]
        np.testing.assert_allclose(xt, [-xl[0], -xl[1], xl[2]], atol=1e-9)


def test_joint_geometry_that_does_not_close_is_rejected(tmp_path):
    text = (models_dir() / "cx_pantograph.xml").read_text()
    bad = re.sub(r'(<site name="SJ2_top_arm" pos=")[^"]*"', r'\g<1>1.19 0 -0.129"', text)
    assert bad != text
    path = tmp_path / "open_loop.xml"
    path.write_text(bad)
    with pytest.raises(InputError, match="joint SJ2.*gap 1.0"):
        load_pantograph(path)


def test_missing_named_part_is_rejected(tmp_path):
    text = (models_dir() / "en50318_2002_pantograph.xml").read_text()
    path = tmp_path / "no_strip_site.xml"
    path.write_text(text.replace('<site name="strip_P" pos="0 0.6 0"/>', ""))
    with pytest.raises(InputError, match="site strip_P"):
        load_pantograph(path)
    (tmp_path / "empty.xml").write_text("")
    with pytest.raises(InputError, match="not a valid MJCF"):
        load_pantograph(tmp_path / "empty.xml")


def test_model_check_summary():
    import json

    from pancat.pantograph.check import check_model

    report = check_model("cx", seconds=0.5)
    assert report["ok"] and report["kind"] == "cx" and not report["warnings"]
    json.dumps(report)  # plain types for the CLI


def test_characteristics_files(tmp_path):
    from pancat.pantograph.check import write_characteristics

    report = write_characteristics("en50318_2002", tmp_path, n_heights=3)
    for name in ("static_curve.png", "receptance.png", "characteristics.json"):
        assert (tmp_path / name).stat().st_size > 0
    # frame spring k2 = 50 N/m in series with the head spring k1 = 4200 N/m
    assert report["slope_N_per_m"] == pytest.approx(-1.0 / (1 / 50.0 + 1 / 4200.0), rel=1e-3)
