"""Traceable outputs: what a summary, a Parquet file and a sweep record say about how
they were made, `pancat run --from` (bit-identical rerun, version checks), the log
flags and the CLI's choices."""

from __future__ import annotations

import json
import logging
import shutil

import numpy as np
import pytest

from pancat.cli import main
from pancat.config import load_scenario
from pancat.provenance import code_identity, environment, resolved_scenario, scenario_from_record
from pancat.resources import scenarios_dir
from pancat.results.summary import CONTRACT_KEYS
from pancat.results.timeseries import (
    CHANNELS,
    UNITS,
    parquet_provenance,
    parquet_units,
    read_parquet,
)

# A short EN 50318 run (4 spans, 100 m travelled, statistics over span 2): about 1 s.
SMALL = ["--set", "catenary.spans=4", "--set", "run.length_m=100", "--set", "run.start_m=30",
         "--set", "analysis.spans=[2, 2]", "--set", "output.plots=false"]
TIMING_KEYS = {"wall_time_s", "setup_time_s", "provenance"}


def _err_lines(capsys) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("prov") / "run"
    assert main(["run", "en50318_300", "--out", str(out), "--quiet", *SMALL]) == 0
    return out


def test_summary_and_parquet_say_how_the_run_was_made(first_run):
    import numba
    import scipy

    summary = json.loads((first_run / "summary.json").read_text())
    prov = summary["provenance"]
    sc = prov["scenario"]
    assert sc["run"]["length_m"] == 100.0 and sc["catenary"]["spans"] == 4  # after --set
    assert sc["analysis"]["spans"] == [2, 2]
    # every default filled in, also of sections the file does not name
    assert sc["contact"] == {"law": "linear", "stiffness_N_per_m": 50_000.0,
                             "damping_Ns_per_m": 0.0, "hysteresis_factor": 0.2}
    assert sc["wind"]["seed"] == 2009 and sc["base_perturbation"]["frequency_hz"] == 1.0
    assert prov["seeds"] == {"wind": None, "imperfections": None}  # no wind in this run
    assert prov["wind_synthesis_s"] is None
    assert prov["compute_path"] == summary["compute_path"] in ("kernel", "reference")
    assert prov["code"] == code_identity()
    assert prov["environment"]["numpy"] == np.__version__
    assert prov["environment"]["scipy"] == scipy.__version__
    assert prov["environment"]["numba"] == numba.__version__
    assert prov["environment"]["mujoco"] and prov["environment"]["python"]
    assert prov["command_line"][:3] == ["pancat", "run", "en50318_300"]
    assert "run.length_m=100" in prov["command_line"]
    assert any(k.startswith("catenary: ") for k in prov["inputs"])
    assert parquet_provenance(first_run / "timeseries.parquet") == prov


def test_parquet_fields_carry_their_units(first_run):
    units = parquet_units(first_run / "timeseries.parquet")
    assert units["t_s"] == "s"
    assert units["leading/force_raw_N"] == "N" and units["leading/force_filtered_N"] == "N"
    assert units["leading/x_m"] == "m" and units["leading/wind_m_per_s"] == "m/s"
    assert set(units) == {"t_s", *(f"leading/{c}" for c in CHANNELS)}
    for name, unit in units.items():  # the unit is also the suffix of the name
        assert name.endswith("_" + UNITS[name.rsplit("/", 1)[-1]].replace("/", "_per_")) \
            or unit == "m/s"


def test_rerun_from_its_own_summary_is_bit_identical(first_run, tmp_path, capsys):
    again = tmp_path / "again"
    assert main(["run", "--from", str(first_run / "summary.json"), "--out", str(again),
                 "--quiet"]) == 0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (first_run, again))
    assert set(CONTRACT_KEYS) <= set(b)
    for key in sorted(set(a) | set(b)):  # every statistic, bit for bit
        if key not in TIMING_KEYS:
            assert a[key] == b[key], key
    assert b["provenance"]["scenario"] == a["provenance"]["scenario"]
    assert b["provenance"]["rerun_of"] == str((first_run / "summary.json").resolve())
    sa, sb = (read_parquet(d / "timeseries.parquet") for d in (first_run, again))
    np.testing.assert_array_equal(sa.t_s, sb.t_s)
    for pa_, pb_ in zip(sa.pantographs, sb.pantographs, strict=True):
        for c in CHANNELS:  # every series, bit for bit (NaN where not computed)
            np.testing.assert_array_equal(getattr(pa_, c), getattr(pb_, c), err_msg=c)


def _with_version(first_run, tmp_path, version: str):
    folder = tmp_path / "old"
    shutil.copytree(first_run, folder)
    data = json.loads((folder / "summary.json").read_text())
    data["provenance"]["code"]["version"] = version
    (folder / "summary.json").write_text(json.dumps(data))
    return folder


def test_a_summary_of_another_version_is_refused_in_one_line(first_run, tmp_path, capsys):
    old = _with_version(first_run, tmp_path, "0.0.1")
    code = main(["run", "--from", str(old), "--out", str(tmp_path / "x"), "--quiet"])
    err = _err_lines(capsys)
    assert code == 2 and len(err) == 1, err
    assert "0.0.1" in err[0] and code_identity()["version"] in err[0]
    assert "--accept-version-mismatch" in err[0]
    assert not (tmp_path / "x").exists()


def test_accept_version_mismatch_runs_and_warns(first_run, tmp_path, capsys):
    old = _with_version(first_run, tmp_path, "0.0.1")
    code = main(["run", "--from", str(old / "summary.json"), "--out", str(tmp_path / "x"),
                 "--accept-version-mismatch"])  # not --quiet: the warning is logged
    err = capsys.readouterr().err
    assert code == 0
    assert "pancat: WARNING:" in err and "0.0.1" in err
    assert json.loads((tmp_path / "x" / "summary.json").read_text())["status"] == "ok"


@pytest.mark.parametrize("args, words", [
    (["run", "en50318_300", "--from", "IN"], ["--from", "no SCENARIO"]),
    (["run", "--from", "IN", "--set", "run.dt_s=1e-3"], ["--from"]),
    (["run", "--from", "NOPROV"], ["provenance", "no resolved scenario"]),
    (["run"], ["SCENARIO", "Missing argument"]),
])
def test_bad_from_exits_2_with_one_line(first_run, args, words, tmp_path, capsys):
    noprov = tmp_path / "noprov.json"
    data = json.loads((first_run / "summary.json").read_text())
    del data["provenance"]
    noprov.write_text(json.dumps(data))
    args = [{"IN": str(first_run), "NOPROV": str(noprov)}.get(a, a) for a in args]
    assert main([*args, "--out", str(tmp_path / "x")]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "Traceback" not in err[0], err
    for w in words:
        assert w in err[0]


def test_every_shipped_scenario_reloads_equal_from_its_record():
    for path in sorted(scenarios_dir().glob("*.toml")):
        sc = load_scenario(path)
        record = json.loads(json.dumps(resolved_scenario(sc)))  # through JSON, as stored
        assert scenario_from_record(record) == sc, path.name


def test_a_wind_run_records_its_seed_and_synthesis_length():
    from pancat.coupling.wind_coupling import wind_params
    from pancat.provenance import run_provenance
    from wind.field import synthesis_length

    sc = load_scenario("pombo2009_d")
    assert sc.wind.any_on
    prov = run_provenance(sc)
    own = sc.run.length_m / sc.run.speed_ms + 1.0  # the run's duration + the 1 s margin
    assert prov["seeds"]["wind"] == sc.wind.seed
    assert prov["wind_synthesis_s"] == pytest.approx(own, rel=1e-12)
    assert prov["wind_synthesis_samples"] == synthesis_length(wind_params(sc.wind), own)
    shared = run_provenance(sc, wind_synthesis_s=3 * own)  # a sweep's longer shared field
    assert shared["wind_synthesis_s"] == 3 * own
    assert shared["wind_synthesis_samples"] >= prov["wind_synthesis_samples"]


def test_environment_names_the_libraries():
    env = environment()
    assert env["numpy"] == np.__version__ and env["python"].count(".") == 2


def test_verbose_and_quiet_set_the_log_level(tmp_path, capsys):
    log = logging.getLogger("pancat")
    missing = str(tmp_path / "none.json")
    for args, level in ((["-v"], logging.INFO), (["-vv"], logging.DEBUG),
                        (["-q"], logging.ERROR), ([], logging.WARNING)):
        assert main([*args, "run", "--from", missing, "--out", str(tmp_path / "x")]) == 2
        assert log.level == level, args
    # after the command, a command's own flags
    assert main(["run", "--from", missing, "--out", str(tmp_path / "x"), "-vv"]) == 2
    assert log.level == logging.DEBUG
    main([])  # back to the default for the other tests
    capsys.readouterr()


def test_help_shows_choices_and_units(capsys):
    for args, words in ((["model", "check", "--help"], ["knee_leading|knee_trailing", "[m]"]),
                        (["study", "--help"], ["pombo2009|imperfect_line|curve"]),
                        (["validate", "--help"], ["en50318"]),
                        (["run", "--help"], ["--from", "--accept-version-mismatch",
                                             "--verbose"])):
        assert main(args) == 0
        out = capsys.readouterr().out
        for w in words:
            assert w in out, (args, w)


def test_an_unknown_study_is_one_line(tmp_path, capsys):
    assert main(["study", "nostudy", "--out", str(tmp_path)]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1 and "pombo2009" in err[0]
