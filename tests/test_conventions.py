"""Package conventions: ``python -m pancat``, the logging setup, one gravity, licence."""

from __future__ import annotations

import io
import logging
import subprocess
import sys
import tomllib
from pathlib import Path

import mujoco
import numpy as np

from pancat.constants import GRAVITY_MS2
from pancat.log import configure_logging, get_logger, level_for
from pancat.resources import models_dir

ROOT = Path(__file__).resolve().parents[1]


def test_python_dash_m_pancat_is_the_command():
    out = subprocess.run([sys.executable, "-m", "pancat", "--version"], capture_output=True,
                         text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    import pancat
    assert pancat.__version__ in out.stdout
    bad = subprocess.run([sys.executable, "-m", "pancat", "run", "no_such_scenario",
                          "--out", "x"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert bad.returncode == 2
    assert len(bad.stderr.strip().splitlines()) == 1


def test_configure_logging_levels_and_no_duplicate_lines():
    assert [level_for(v) for v in (-5, -1, 0, 1, 2, 9)] == [
        logging.ERROR, logging.ERROR, logging.WARNING, logging.INFO, logging.DEBUG,
        logging.DEBUG]
    log = get_logger("pancat.coupling.start")
    first, second = io.StringIO(), io.StringIO()
    configure_logging(0, first)
    log.info("hidden")
    log.warning("shown once")
    configure_logging(1, second)          # replaces the handler: no line goes to both
    log.info("settling discarded")
    log.debug("hidden too")
    assert first.getvalue() == "pancat: WARNING: shown once\n"
    assert second.getvalue() == "pancat: INFO: settling discarded\n"
    configure_logging(-1, second)
    log.warning("quiet")
    assert "quiet" not in second.getvalue()
    assert get_logger("wind_helper").name == "pancat.wind_helper"
    configure_logging(0)


def test_every_shipped_model_uses_the_one_gravity():
    for path in models_dir().glob("*.xml"):
        model = mujoco.MjModel.from_xml_path(str(path))
        assert tuple(model.opt.gravity) == (0.0, 0.0, -GRAVITY_MS2), path.name
    from pancat.catenary import statics
    from pancat.pantograph import base_motion, cx_mjcf
    assert statics.GRAVITY == cx_mjcf.GRAVITY == -base_motion.GRAVITY_WORLD[2] == GRAVITY_MS2


def test_licence_matches_the_package_metadata():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["license"]["text"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert "pandas" not in " ".join(meta["dependencies"])   # declared only if imported


def test_one_cx_linkage_for_the_model_builder_and_the_wind_package():
    import math

    import wind.cx_geometry as shared
    from pancat.pantograph import cx_geometry, cx_mjcf
    from wind import cx_kinematics

    assert cx_mjcf.g is cx_geometry
    assert cx_geometry.assemble_planar is shared.assemble_planar
    assert cx_geometry.TABLE2_POINTS is shared.TABLE2_POINTS
    for alpha in (math.radians(12.0), cx_kinematics.HOME_ALPHA, math.radians(38.0)):
        a, b = cx_kinematics.assemble(alpha), shared.assemble_planar(alpha)
        assert {n: (p.x, p.z, p.theta) for n, p in a.items()} == {
            n: (p.x, p.z, p.theta) for n, p in b.items()}
    assert cx_kinematics.HOME_ALPHA == shared.table1_alpha()


def test_public_scipy_only_and_the_csr_kernel_matches_scipy_bit_for_bit():
    import scipy.sparse as sp

    from pancat.catenary.loads import csr_matvec_add

    for path in [*(ROOT / "pancat").rglob("*.py"), *(ROOT / "wind").rglob("*.py")]:
        text = path.read_text()
        assert "scipy.sparse._" not in text and "from scipy._" not in text, path
    rng = np.random.default_rng(3)
    m = sp.random(40, 43, density=0.3, random_state=4, format="csr")
    x, y0 = rng.normal(size=43), rng.normal(size=40)
    y = y0.copy()
    csr_matvec_add(m.indptr, m.indices, m.data, x, y)
    expected = y0.copy()  # the same order of operations as SciPy's CSR kernel
    for i in range(40):
        acc = expected[i]
        for k in range(m.indptr[i], m.indptr[i + 1]):
            acc += m.data[k] * x[m.indices[k]]
        expected[i] = acc
    np.testing.assert_array_equal(y, expected)
    np.testing.assert_allclose(y, y0 + m @ x, rtol=1e-13, atol=1e-13)


def test_studies_and_validation_do_not_import_the_cli():
    for path in [*(ROOT / "pancat" / "studies").rglob("*.py"),
                 *(ROOT / "pancat" / "validation").rglob("*.py")]:
        text = path.read_text()
        assert "pancat.cli" not in text, path  # helpers live in pancat.runs
