"""`python -m pancat.precompile`: its exit status says whether the kernels are ready."""

from __future__ import annotations

import pancat.kernels as pk
import pancat.precompile as pre


def test_a_kernel_that_fell_back_fails_the_precompile(monkeypatch, capsys):
    monkeypatch.setattr(pre, "CASES", pre.CASES[:1])  # the EN 50318 ensemble only
    monkeypatch.setattr(pk, "_failed", [])
    assert pre.main() == 0
    assert "kernels ready (kernel path)" in capsys.readouterr().out
    import pancat.simulation as sim

    run = sim.run_ensemble

    def failing(*args, **kwargs):  # a kernel fails during the case, as kernel_failed does
        pk._failed.append("catenary.fe_step")  # what kernel_failed records
        return run(*args, **kwargs)

    monkeypatch.setattr(sim, "run_ensemble", failing)
    assert pre.main() == 1
    assert "did not compile: catenary.fe_step" in capsys.readouterr().err


def test_on_the_reference_path_there_is_nothing_to_compile(monkeypatch, capsys):
    monkeypatch.setenv(pk.ENV_VAR, "reference")
    monkeypatch.setattr(pre, "CASES", ())  # nothing may run
    assert pre.main() == 0
    assert "nothing to compile" in capsys.readouterr().out
