"""The compiled FE kernels against the LAPACK/BLAS reference path, and their fallbacks."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from catenary_cases import en50318, lateral_gust, moving_loads

import pancat.kernels as pk
from pancat.catenary import CatenaryIntegrator, build_model
from pancat.catenary.ensemble import KernelPlane
from pancat.catenary.stepper import PlaneStepper

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(not pk.NUMBA_AVAILABLE, reason="numba not available")


@pytest.fixture(scope="module")
def both():
    return build_model(en50318(spans=3), planes="both")


def _drive(cat, model, steps, k=2):
    """Moving point load of member k's case plus a changing lateral gust on the contact wire;
    returns the most droppers seen slack at once."""
    most = 0
    for i in range(steps):
        x, fz, fy = moving_loads(k + 1, i, cat.dt)
        cat.set_point_loads([x[k, 0]], [fz[k, 0]], [fy[k, 0]])
        if i % 10 == 0:
            cat.set_distributed_loads("contact", qy=lateral_gust(model, k, i))
        cat.step()
        most = max(most, int(cat.slack.slack.sum()))
    return most


@pytest.mark.parametrize("scheme", ["newmark", "hht"])
def test_kernel_equals_lapack_path_after_2000_steps_with_slack_droppers(both, scheme):
    runs = {}
    for path in ("kernel", "reference"):
        cat = CatenaryIntegrator(both, dt=2e-4, scheme=scheme, path=path)
        assert cat.path == path
        runs[path] = (cat, _drive(cat, both, 2000))
    (ker, slack_k), (ref, slack_r) = runs["kernel"], runs["reference"]
    assert slack_k >= 2 and slack_k == slack_r  # droppers did go slack, the same ones
    assert np.array_equal(ker.slack.slack, ref.slack.slack)
    for plane in ("vertical", "lateral"):
        u_k, u_r = ker.steppers[plane].u, ref.steppers[plane].u
        v_k, v_r = ker.steppers[plane].v, ref.steppers[plane].v
        assert np.abs(u_r).max() > 1e-3
        assert np.abs(u_k - u_r).max() <= 1e-10 * np.abs(u_r).max(), plane
        # v = gamma / (beta dt) (u_new - u) + ...: the roundoff of u, amplified by the
        # difference over a step (measured 1.5e-10 relative after 2000 steps, lateral)
        assert np.abs(v_k - v_r).max() <= 1e-9 * np.abs(v_r).max(), plane
    u_max = max(np.abs(ref.steppers[p].u).max() for p in ("vertical", "lateral"))
    v_max = max(np.abs(ref.steppers[p].v).max() for p in ("vertical", "lateral"))
    out_k, out_r = np.empty(6), np.empty(6)
    for x in (35.0, 60.0, 87.3):  # z, y, dz/dt, dy/dt, dz/dx, dy/dx
        ker.read_contact_wire(x, out_k)
        ref.read_contact_wire(x, out_r)
        np.testing.assert_allclose(out_k[[0, 1, 4, 5]], out_r[[0, 1, 4, 5]], rtol=0,
                                   atol=1e-10 * u_max)
        np.testing.assert_allclose(out_k[2:4], out_r[2:4], rtol=0, atol=1e-9 * v_max)
    np.testing.assert_allclose(ker.dropper_forces(), ref.dropper_forces(), rtol=0, atol=1e-7)
    np.testing.assert_allclose(ker.steady_arm_uplift(), ref.steady_arm_uplift(), atol=1e-13)


def _banded_spd(n, kd, rng, diag):
    """A random symmetric positive-definite band matrix, lower band storage (kd + 1, n)."""
    ab = np.zeros((kd + 1, n))
    ab[1:] = rng.uniform(-1.0, 1.0, (kd, n))
    ab[0] = diag + 2.0 * kd
    for d in range(1, kd + 1):
        ab[d, n - d:] = 0.0
    return ab


@pytest.mark.parametrize("members", [1, 3])
def test_wider_band_kd11_steps_like_the_reference(members):
    """A synthetic SPD system of half-bandwidth 11 (several wires per station)."""
    rng = np.random.default_rng(7)
    n, kd, dt = 300, 11, 1e-3
    mass = _banded_spd(n, kd, rng, 1.0) * 1e-3
    stiff = _banded_spd(n, kd, rng, 5.0) * 1e4
    kp = KernelPlane(mass, stiff, dt, (0.1, 1e-4), "hht", -0.1, members)
    refs = [PlaneStepper(mass, stiff, dt, (0.1, 1e-4), "hht", -0.1) for _ in range(members)]
    for step in range(60):
        for k, st in enumerate(refs):
            load = np.sin(0.1 * np.arange(n) * (k + 1) + 0.3 * step)
            kp.f[:n, k] = load
            st.f_ext[:] = load
            st.begin()
            st.finish()
        assert kp.step(members) == 0
    for k, st in enumerate(refs):
        assert np.abs(st.u).max() > 1e-6
        assert np.abs(kp.u[:n, k] - st.u).max() <= 1e-11 * np.abs(st.u).max()
        assert np.abs(kp.a[:n, k] - st.a).max() <= 1e-10 * np.abs(st.a).max()
    assert not np.any(kp.u[n])  # the padding row stays 0


def test_compute_path_environment_overrides_auto(both, monkeypatch):
    monkeypatch.setenv("PANCAT_COMPUTE_PATH", "reference")
    assert pk.kernel_path("auto") == "reference"
    assert CatenaryIntegrator(both, dt=2e-4).path == "reference"
    assert pk.kernel_path("kernel") == "kernel"  # an explicit request wins
    monkeypatch.setenv("PANCAT_COMPUTE_PATH", "fast")
    with pytest.raises(ValueError, match="PANCAT_COMPUTE_PATH"):
        pk.kernel_path("auto")
    with pytest.raises(ValueError, match="path must be one of"):
        pk.kernel_path("gpu")


def test_a_kernel_that_fails_to_compile_falls_back_with_one_warning(both, monkeypatch, capsys):
    from numba.core.errors import TypingError

    from pancat.catenary import kernels as kn

    def broken(*args):
        raise TypingError("simulated: cannot type this kernel")

    monkeypatch.setattr(pk, "_failed", [])
    monkeypatch.setattr(pk, "_warned", set())
    monkeypatch.setattr(kn, "fe_step", broken)
    cats = [CatenaryIntegrator(both, dt=2e-4) for _ in range(2)]
    assert [c.path for c in cats] == ["reference", "reference"]
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fe_step" in err[0] and "reference" in err[0]
    cats[0].set_point_loads([50.0], [100.0])
    cats[0].step()
    assert cats[0].contact_wire_at(50.0).dz_dt > 0.0


_SUBPROCESS = """
import sys
{setup}
sys.path.insert(0, {tests!r})
import numpy as np
import pancat.kernels as pk
from catenary_cases import en50318, moving_loads
from pancat.catenary import CatenaryIntegrator, build_model
model = build_model(en50318(spans=2))
cats = [CatenaryIntegrator(model, dt=2e-4, path=p) for p in ("auto", "reference")]
for i in range(300):
    x, fz, _ = moving_loads(1, i, 2e-4)
    for c in cats:
        c.set_point_loads([x[0, 0]], [fz[0, 0]])
        c.step()
u = [c.steppers["vertical"].u for c in cats]
print(cats[0].path, pk.NUMBA_AVAILABLE, pk.caching_enabled(),
      float(np.abs(u[0] - u[1]).max() / np.abs(u[1]).max()))
"""


def _run(setup: str) -> tuple[list[str], list[str]]:
    code = _SUBPROCESS.format(setup=setup, tests=str(ROOT / "tests"))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("PANCAT_COMPUTE_PATH", None)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout.split(), [ln for ln in done.stderr.splitlines() if ln.strip()]


def test_without_numba_the_reference_path_runs_with_one_warning():
    out, err = _run("sys.modules['numba'] = None  # numba missing")
    assert out[:3] == ["reference", "False", "False"] and float(out[3]) == 0.0
    assert len(err) == 1 and err[0].startswith("pancat: numba is not installed")


def test_without_a_writable_cache_kernels_compile_uncached_with_one_warning():
    """numba's "no locator available" (read-only install), simulated by emptying numba's
    list of cache locators: the kernels still run, compiled in this process."""
    out, err = _run("import numba.core.caching as c; c.CacheImpl._locator_classes = []")
    assert out[:3] == ["kernel", "True", "False"]
    assert float(out[3]) <= 1e-10
    assert len(err) == 1 and "no writable numba cache" in err[0]


@pytest.mark.parametrize("constant", [False, True])
def test_distributed_loads_of_many_members_are_each_members_own_bits(constant):
    """The nodal loads of N members (the integrator's column-major state) equal bit for
    bit the one-member sums of each member alone, and a dense L @ q to roundoff."""
    from pancat.catenary import kernels as kn

    rng = np.random.default_rng(7)
    n, n_q, n_members = 57, 40, 6
    dense = np.zeros((n, n_q))
    for i in range(n):  # up to three entries a row, some rows empty
        cols = rng.choice(n_q, size=int(rng.integers(0, 4)), replace=False)
        dense[i, cols] = rng.standard_normal(cols.size)
    from scipy.sparse import csr_matrix
    csr = csr_matrix(dense)
    cols, coef = kn.padded_rows(csr.indptr, csr.indices, csr.data)
    q = np.asfortranarray(rng.standard_normal((n_q, n_members + 2)))  # 2 spare columns
    f_const = (np.asfortranarray(rng.standard_normal((n + 1, n_members + 2))) if constant
               else np.zeros((0, 0)))
    f = np.full((n + 1, n_members + 2), np.nan, order="F")
    kn.distributed_nodal_rows(cols, coef, q, f, n_members, f_const)
    for k in range(n_members):  # each member alone, its own contiguous column
        fk = np.full((n + 1, 1), np.nan)
        ck = np.ascontiguousarray(f_const[:, k : k + 1]) if constant else f_const
        kn.distributed_nodal_rows(cols, coef, np.ascontiguousarray(q[:, k : k + 1]), fk, 1, ck)
        assert np.array_equal(f[:n, k], fk[:n, 0])
    want = dense @ q[:, :n_members] + (f_const[:n, :n_members] if constant else 0.0)
    np.testing.assert_allclose(f[:n, :n_members], want, rtol=1e-13, atol=1e-13)
    assert np.all(np.isnan(f[:, n_members:])) and np.all(np.isnan(f[n]))
