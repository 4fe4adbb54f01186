"""The fused contact pass (`pancat.kernels.contact_pass`) and its address table.

The pass does in one compiled call what the loop otherwise does in four (read-out,
contact, FE point loads, the supports' record); it must give the same bits, for a mixed
ensemble whose members dewire and diverge, and for a Pombo run in both planes with wind.
"""

from __future__ import annotations

import numpy as np
import pytest
from coupling_cases import narrow_strip_pantograph
from test_ensemble_runs import _small

import pancat.simulation
from pancat.config import load_scenario
from pancat.coupling.ensemble_loop import EnsembleLoop
from pancat.kernels import table
from pancat.kernels.contact_pass import SLOT_KINDS
from pancat.simulation import prepare_ensemble


def _run(scenarios, fused: bool, steps: int | None = None, compiles: bool = True):
    """Every member's record and final FE state, the fused pass on or off."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(EnsembleLoop, "FUSED_CONTACT", fused)
        mp.setattr(pancat.simulation, "check_stable", lambda *args: None)
        prep = prepare_ensemble(scenarios)
        loop = prep.loop
        n = steps or max(m.n_steps for m in loop.members)
        for m in loop.members:
            m.n_steps = min(m.n_steps, n)
        loop.start_recording()
        outcomes = loop.run()
    assert (loop._pass is not None) == (fused and compiles)
    st = loop.store
    planes = loop.catenary.kplanes
    state = [np.array(getattr(kp, q)) for kp in planes.values() for q in ("u", "v", "a")]
    return ([o.status for o in outcomes], [o.steps for o in outcomes],
            [st.t_s, st.rec, st.support, st.wind, st.counts, loop.stops, *state])


def _identical(a, b) -> None:
    assert a[0] == b[0] and a[1] == b[1]
    for x, y in zip(a[2], b[2], strict=True):
        assert x.shape == y.shape
        assert np.array_equal(x, y, equal_nan=True)


def test_the_pass_gives_the_separate_calls_bits_when_members_dewire_and_diverge(tmp_path):
    narrow = narrow_strip_pantograph(tmp_path)
    scenarios = [_small(250.0), _small(300.0), _small(300.0, model=narrow),
                 _small(280.0, stiffness=1e9)]
    fused, separate = _run(scenarios, True), _run(scenarios, False)
    assert fused[0][0] == "ok" and fused[0][2] == "dewirement"
    assert fused[0][3].startswith("diverged")
    _identical(fused, separate)


def test_the_pass_gives_the_separate_calls_bits_in_both_planes_with_wind():
    sc = load_scenario("pombo2009_d", ["catenary.spans=8", "run.start_m=54",
                                       "run.length_m=60", "analysis.skip_m=0"])
    _identical(_run([sc], True, steps=400), _run([sc], False, steps=400))


def test_an_x_outside_the_line_is_the_separate_calls_error():
    prep = prepare_ensemble([_small(300.0)])
    loop = prep.loop
    loop.step()
    loop.motion[:, 0] = 1e6  # the base far past the line's end
    with pytest.raises(ValueError, match=r"x = .* m \(member 0, pantograph 0\) is "
                                         r"outside the line"):
        loop.step()


def test_a_table_checks_kinds_and_views_the_arrays_in_place():
    a = np.arange(6.0).reshape(2, 3)
    f = np.asfortranarray(np.arange(6.0).reshape(3, 2))
    i = np.arange(4, dtype=np.int64)
    tab = table.ArrayTable([(a, "f64", 2), (f, "f64F", 2), (i, "i64", 1)])
    assert tab.matches([a, f, i]) and not tab.matches([a.copy(), f, i])
    assert table.f64_2(tab.table, 0) is a and table.i64_1(tab.table, 2) is i
    with pytest.raises(ValueError, match="slot 0: expected 1-D f64, got 1-D int64"):
        table.ArrayTable([(i, "f64", 1)])
    with pytest.raises(ValueError, match="contiguous"):
        table.ArrayTable([(a.T, "f64", 2)])
    with pytest.raises(ValueError, match="a view of another bound array"):
        table.ArrayTable([(a, "f64", 2), (a.reshape(-1), "f64", 1)])
    assert len(SLOT_KINDS) == 43


def test_compiled_views_read_and_write_the_bound_arrays():
    from pancat.kernels import njit

    @njit(cache=False)
    def bump(tab):
        x = table.f64_2f(tab, 0)
        k = table.i64_1(tab, 1)
        b = table.b1_1(tab, 2)
        x[1, 0] += 10.0
        k[0] += 1
        b[0] = True
        return x[0, 1]

    f = np.asfortranarray(np.arange(6.0).reshape(3, 2))
    k = np.zeros(2, dtype=np.int64)
    b = np.zeros(3, dtype=bool)
    tab = table.ArrayTable([(f, "f64F", 2), (k, "i64", 1), (b, "b1", 1)])
    assert bump(tab.table) == f[0, 1]
    assert f[1, 0] == 12.0 and k[0] == 1 and b[0]


def test_a_pass_that_does_not_compile_falls_back_to_the_separate_calls(monkeypatch, capsys):
    from numba.core.errors import TypingError

    import pancat.kernels as pk
    from pancat.kernels import contact_pass as kpass

    real = kpass.contact_pass

    def broken(*args):
        raise TypingError("simulated: cannot type this kernel")

    broken.py_func = real.py_func  # type: ignore[attr-defined]
    monkeypatch.setattr(pk, "_failed", [])
    monkeypatch.setattr(pk, "_warned", set())
    scenarios = [_small(300.0)]
    separate = _run(scenarios, False, steps=300)
    monkeypatch.setattr(kpass, "contact_pass", broken)
    # the first step runs the pass's Python form (its table views from the registry),
    # the others the separate compiled calls: the same bits
    _identical(_run(scenarios, True, steps=300, compiles=False), separate)
    err = capsys.readouterr().err
    assert "contact_pass" in err and pk.failed_kernels() == ["contact_pass"]


def test_the_pantographs_wind_in_one_call_gives_the_python_loops_bits(monkeypatch):
    """`kernels.wind_loads.pantograph_wrenches` (rows, external wrenches and
    `sync_wrenches` of every pantograph in one call) against the table rows written by
    the Python loop: the same record, bit for bit."""
    from pancat.coupling.wind_ensemble import EnsembleWind

    sc = load_scenario("pombo2009_d", ["catenary.spans=8", "run.start_m=54",
                                       "run.length_m=60", "analysis.skip_m=0"])
    one_call = _run([sc], True, steps=400)
    bind = EnsembleWind._bind_wrenches

    def python_loop(self, tabs):
        bind(self, tabs)
        assert self._w_bind is not None  # the one call would have run
        self._w_bind = None

    monkeypatch.setattr(EnsembleWind, "_bind_wrenches", python_loop)
    _identical(one_call, _run([sc], True, steps=400))


def test_the_pass_binds_point_load_buffers_that_grew():
    """Buffers reallocated mid-run (`ensure_point_capacity`) are bound again: the pass
    goes on, with the bits of the separate calls."""
    records = []
    for fused in (True, False):
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(EnsembleLoop, "FUSED_CONTACT", fused)
            loop = prepare_ensemble([_small(300.0)]).loop
            loop.start_recording(301)
            for i in range(300):
                if i == 100:
                    for kp in loop.catenary.kplanes.values():
                        old = kp.pl_dof
                        kp.ensure_point_capacity(64)  # new, larger buffers
                        assert kp.pl_dof is not old
                loop.step()
            assert (loop._pass is not None) == fused
            records.append((loop.store.rec.copy(), loop.catenary.kplanes["vertical"].u.copy()))
    for x, y in zip(*records, strict=True):
        assert np.array_equal(x, y, equal_nan=True)
