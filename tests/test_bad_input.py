"""Bad input of every kind: exit 2, one line on stderr naming what is wrong, no traceback,
nothing written (not the output folder, not a MuJoCo log in the working directory).

Each case builds its input files in ``tmp/in``, runs ``pancat.cli.main`` in-process from
an empty working directory ``tmp/cwd`` with the output at ``tmp/out``, and checks the
message names the file and the field (through every indirection: sweep -> base scenario
-> catenary file).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pancat.cli import main
from pancat.resources import data_dir, models_dir, scenarios_dir

EN = scenarios_dir() / "en50318_300.toml"
LN5 = data_dir("catenaries") / "ln5.toml"
CX = models_dir() / "cx_pantograph.xml"
TWO_MASS = models_dir() / "en50318_2002_pantograph.xml"
DEMO = scenarios_dir() / "sweeps" / "two_span_demo.toml"
SMALL = ["--set", "catenary.spans=4", "--set", "run.length_m=130", "--set", "run.start_m=30",
         "--set", "analysis.spans=[2, 2]"]


def _scenario(catenary: str = '"en50318_2002"', model: str = '"en50318_2002"',
              extra: str = "", run: str = "") -> str:
    return (f'title = "t"\n[run]\nspeed_kmh = 300.0\nlength_m = 130.0\nstart_m = 30.0\n{run}'
            f'[catenary]\nname = {catenary}\nspans = 4\n'
            f'[[pantographs]]\nmodel = {model}\n[analysis]\nspans = [2, 2]\n{extra}')


def _force_file(t_end: float, rows: str | None = None) -> str:
    head = "# pancat wind force file 1\n# component = lower_arm\n# body = lower_arm\n"
    if rows is None:
        rows = "".join(f"{t:.3f} 1 2 3 0 0 0\n" for t in (0.0, t_end / 2, t_end))
    return head + rows


def _pombo_forces(folder: str = '"forces"') -> str:
    return (f'title = "t"\n[run]\nspeed_kmh = 300.0\nlength_m = 120.0\nstart_m = 60.0\n'
            f'dt_s = 1e-3\n[catenary]\nname = "ln5"\nspans = 5\n[[pantographs]]\nmodel = "cx"\n'
            f'[wind]\non_pantograph = true\nforce_files = {folder}\n[analysis]\nskip_m = 30.0\n')


def _sweep(body: str) -> str:
    return (f'base = "pombo2009_a"\nset = ["catenary.spans=2", "run.start_m=2.0", '
            f'"run.length_m=36.0", "analysis.skip_m=5.0", "wind.on_pantograph=true"]\n{body}')


LN5_OVERLAP = (data_dir("catenaries") / "ln5_overlap.toml").read_text()


def _overlap(old: str = "", new: str = "", scenario: str = "") -> dict:
    """A scenario on a copy of ln5_overlap with `old` replaced by `new` in the catenary."""
    assert old in LN5_OVERLAP
    run = ('title = "t"\n[run]\nspeed_kmh = 300.0\nlength_m = 100.0\nstart_m = 60.0\n'
           '[catenary]\nname = "IN/c.toml"\nelement_size_m = 1.0\n[[pantographs]]\n'
           'model = "cx"\n[analysis]\nskip_m = 10.0\n')
    return {"c.toml": LN5_OVERLAP.replace(old, new), "s.toml": run + scenario}


GRID = '[grid]\nspeed_kmh = [200.0]\nwind_speed_ms = [0.0]\n'
LATIN1 = 'title = "Caténaire"\n'.encode("latin-1")

# (id, files {name: text or bytes}, argv (IN/ and OUT are replaced), words in the message)
CASES = [
    # --- scenario files
    ("scn-unknown-key", {"s.toml": _scenario(extra="bogus = 1\n")}, ["run", "IN/s.toml"],
     ["s.toml", "bogus"]),
    ("scn-missing-key", {"s.toml": _scenario().replace("speed_kmh = 300.0\n", "")},
     ["run", "IN/s.toml"], ["s.toml", "run.speed_kmh", "missing"]),
    ("scn-wrong-type", {"s.toml": _scenario().replace("300.0", '"fast"')},
     ["run", "IN/s.toml"], ["run.speed_kmh", "number"]),
    ("scn-negative-length", {"s.toml": _scenario().replace("130.0", "-1.0")},
     ["run", "IN/s.toml"], ["run.length_m", "> 0"]),
    ("scn-latin1-title", {"s.toml": LATIN1 + _scenario().split("\n", 1)[1].encode()},
     ["run", "IN/s.toml"], ["s.toml", "UTF-8"]),
    ("scn-binary", {"s.toml": bytes(range(256)) * 4}, ["run", "IN/s.toml"], ["s.toml", "UTF-8"]),
    ("scn-nul-bytes", {"s.toml": "title = 'x'\0\n"}, ["run", "IN/s.toml"], ["s.toml", "text"]),
    ("scn-toml-syntax", {"s.toml": "[run\nspeed_kmh = 1\n"}, ["run", "IN/s.toml"],
     ["s.toml", "TOML"]),
    ("scn-is-folder", {"d.toml/x": "x"}, ["run", "IN/d.toml"], ["d.toml", "folder"]),
    ("scn-empty-name", {}, ["run", ""], ["scenario"]),
    ("scn-missing-file", {}, ["run", "IN/nope.toml"], ["nope.toml"]),
    ("scn-no-pantograph", {"s.toml": _scenario().replace(
        '[[pantographs]]\nmodel = "en50318_2002"\n', "").replace(
        'title = "t"\n', 'title = "t"\npantographs = []\n')},
     ["run", "IN/s.toml"], ["pantographs", "at least one"]),
    ("scn-unknown-catenary", {"s.toml": _scenario(catenary='"no_line"')}, ["run", "IN/s.toml"],
     ["s.toml", "catenary.name", "no_line"]),
    ("scn-window-reversed", {"s.toml": _scenario().replace("spans = [2, 2]",
                                                           "window_m = [100.0, 50.0]")},
     ["run", "IN/s.toml"], ["analysis.window_m", "greater"]),
    ("scn-filter-nyquist", {"s.toml": _scenario(extra="filter_hz = 600.0\n")},
     ["run", "IN/s.toml"], ["analysis.filter_hz", "Nyquist"]),
    ("scn-perturbation-nyquist", {"s.toml": _scenario() + "[base_perturbation]\n"
                                  "bounce_amplitude_m = 0.01\nfrequency_hz = 800.0\n"},
     ["run", "IN/s.toml", "--set", "run.dt_s=1e-3"], ["base_perturbation.frequency_hz",
                                                      "Nyquist"]),
    ("scn-speed-absurd", {}, ["run", "en50318_300", "--set", "run.speed_kmh=1e7"],
     ["run.speed_kmh", "record"]),
    ("scn-stiffness-1", {}, ["run", "en50318_300", "--set", "contact.stiffness_N_per_m=1"],
     ["contact.stiffness_N_per_m", "7 cm"]),
    ("scn-stiffness-unstable", {}, ["run", "en50318_300", "--set",
                                    "contact.stiffness_N_per_m=1e8"],
     ["contact.stiffness_N_per_m", "unstable"]),
    ("scn-start-beyond-line", {}, ["run", "en50318_300", *SMALL, "--set", "run.start_m=500"],
     ["run.start_m", "beyond the line"]),
    ("scn-run-too-long", {}, ["run", "en50318_300", "--set", "run.length_m=5000"],
     ["run.length_m", "beyond"]),
    ("scn-negative-seed", {}, ["run", "pombo2009_a", "--set", "wind.seed=-3"],
     ["wind.seed", ">= 0"]),
    ("scn-dt-range", {}, ["run", "en50318_300", "--set", "run.dt_s=0.5"], ["run.dt_s"]),
    ("scn-orientation", {}, ["run", "pombo2009_a", "--set", "pantographs.0.orientation=sideways"],
     ["pantographs[0].orientation"]),
    ("scn-nan", {}, ["run", "en50318_300", "--set", "run.speed_kmh=nan"],
     ["run.speed_kmh", "finite"]),
    ("scn-inf", {}, ["run", "en50318_300", "--set", "run.length_m=inf"],
     ["run.length_m", "finite"]),
    ("scn-planes", {}, ["run", "en50318_300", "--set", "catenary.planes=\"diagonal\""],
     ["catenary.planes"]),
    # --- --set
    ("set-no-equals", {}, ["run", "en50318_300", "--set", "run.speed_kmh"], ["key=value"]),
    ("set-empty-key", {}, ["run", "en50318_300", "--set", "=5"], ["key=value"]),
    ("set-bad-index", {}, ["run", "en50318_300", "--set", "pantographs.3.model=cx"],
     ["pantographs.3", "index"]),
    ("set-not-table", {}, ["run", "en50318_300", "--set", "run.speed_kmh.x=1"],
     ["run.speed_kmh", "table"]),
    ("set-unknown-key", {}, ["run", "en50318_300", "--set", "wind.bogus=1"], ["wind.bogus"]),
    ("set-bool-for-float", {}, ["run", "en50318_300", "--set", "run.speed_kmh=true"],
     ["run.speed_kmh"]),
    # --- catenary files (named by a scenario: both files and fields in the message)
    ("cat-zero-spans", {"line.toml": LN5.read_text().replace("count = 20", "count = 0"),
                        "s.toml": _scenario(catenary='"IN/line.toml"').replace("spans = 4\n", "")},
     ["run", "IN/s.toml"], ["s.toml", "catenary.name", "line.toml", "spans.count"]),
    ("cat-unknown-key", {"line.toml": LN5.read_text() + "\nbogus = 1\n",
                         "s.toml": _scenario(catenary='"IN/line.toml"')},
     ["run", "IN/s.toml"], ["catenary.name", "line.toml", "bogus"]),
    ("cat-latin1", {"line.toml": LN5.read_text().replace("description", "#é\ndescription")
                    .encode("latin-1", errors="replace"),
                    "s.toml": _scenario(catenary='"IN/line.toml"')},
     ["run", "IN/s.toml"], ["catenary.name", "line.toml", "UTF-8"]),
    ("cat-folder", {"line.toml/x": "x", "s.toml": _scenario(catenary='"IN/line.toml"')},
     ["run", "IN/s.toml"], ["catenary.name", "folder"]),
    ("cat-missing-table", {"line.toml": LN5.read_text().split("[damping]")[0],
                           "s.toml": _scenario(catenary='"IN/line.toml"')},
     ["run", "IN/s.toml"], ["catenary.name", "damping", "missing"]),
    ("cat-dropper-outside", {"line.toml": LN5.read_text().replace("presag_m", "# x\npresag_m")
                             .replace("dropper_positions_m = [", "dropper_positions_m = [-1.0, "),
                             "s.toml": _scenario(catenary='"IN/line.toml"')},
     ["run", "IN/s.toml"], ["catenary.name", "dropper_positions_m"]),
    # --- MJCF files
    ("mjcf-parse", {"p.xml": "<mujoco>\n<worldbody>\n<body name='a'></wrong></worldbody>"
                             "</mujoco>\n", "s.toml": _scenario(model='"IN/p.xml"')},
     ["run", "IN/s.toml"], ["pantographs.0.model", "p.xml", "MJCF"]),
    ("mjcf-no-strip", {"p.xml": TWO_MASS.read_text().replace('name="strip"', 'name="head"'),
                       "s.toml": _scenario(model='"IN/p.xml"')},
     ["run", "IN/s.toml"], ["pantographs.0.model", "strip"]),
    ("mjcf-latin1", {"p.xml": TWO_MASS.read_text().replace("<mujoco", "<!-- é -->\n<mujoco", 1)
                     .encode("latin-1", errors="replace"), "s.toml": _scenario(model='"IN/p.xml"')},
     ["run", "IN/s.toml"], ["pantographs.0.model", "UTF-8"]),
    ("mjcf-folder", {"p.xml/x": "x", "s.toml": _scenario(model='"IN/p.xml"')},
     ["run", "IN/s.toml"], ["pantographs.0.model", "folder"]),
    ("mjcf-missing", {"s.toml": _scenario(model='"IN/none.xml"')}, ["run", "IN/s.toml"],
     ["pantographs.0.model", "none.xml"]),
    ("mjcf-no-base", {"p.xml": TWO_MASS.read_text().replace('name="base"', 'name="foot"'),
                      "s.toml": _scenario(model='"IN/p.xml"')},
     ["run", "IN/s.toml"], ["pantographs.0.model", "base"]),
    ("mjcf-check-parse", {"p.xml": "<mujoco><worldbody></mujoco>"}, ["model", "check", "IN/p.xml"],
     ["p.xml", "MJCF"]),
    ("mjcf-check-folder", {"p.xml/x": "x"}, ["model", "check", "IN/p.xml"], ["folder"]),
    # --- wind force files
    ("force-short", {"s.toml": _pombo_forces(), "forces/Wind_Lower_Arm.DAT": _force_file(0.5)},
     ["run", "IN/s.toml"], ["wind.force_files", "Wind_Lower_Arm.DAT", "covers"]),
    ("force-columns", {"s.toml": _pombo_forces(),
                       "forces/Wind_Lower_Arm.DAT": _force_file(2.0, "0 1 2 3\n1 1 2 3\n")},
     ["run", "IN/s.toml"], ["wind.force_files", "line 4", "columns"]),
    ("force-not-number", {"s.toml": _pombo_forces(),
                          "forces/Wind_Lower_Arm.DAT": _force_file(2.0, "0 1 2 x 0 0 0\n")},
     ["run", "IN/s.toml"], ["Wind_Lower_Arm.DAT", "Fz_N"]),
    ("force-no-folder", {"s.toml": _pombo_forces('"nowhere"')}, ["run", "IN/s.toml"],
     ["wind.force_files", "no such folder"]),
    ("force-time-back", {"s.toml": _pombo_forces(), "forces/Wind_Lower_Arm.DAT":
                         _force_file(2.0, "0 1 2 3 0 0 0\n2 1 2 3 0 0 0\n1 1 2 3 0 0 0\n")},
     ["run", "IN/s.toml"], ["t_s", "increase"]),
    ("force-folder-is-file", {"s.toml": _pombo_forces('"f.txt"'), "f.txt": "x"},
     ["run", "IN/s.toml"], ["wind.force_files", "not a folder"]),
    # --- sweep files
    ("sweep-negative-seed", {"w.toml": _sweep("seeds = [-1]\n" + GRID)}, ["sweep", "IN/w.toml"],
     ["w.toml", "seeds", ">= 0"]),
    ("sweep-duplicate-seed", {"w.toml": _sweep("seeds = [1, 1]\n" + GRID)},
     ["sweep", "IN/w.toml"], ["seeds", "distinct"]),
    ("sweep-unknown-base", {"w.toml": _sweep(GRID).replace("pombo2009_a", "nobase")},
     ["sweep", "IN/w.toml"], ["w.toml", "base", "nobase"]),
    ("sweep-bad-set", {"w.toml": _sweep(GRID).replace('"wind.on_pantograph=true"',
                                                      '"wind.bogus=1"')},
     ["sweep", "IN/w.toml"], ["w.toml", "wind.bogus"]),
    ("sweep-latin1", {"w.toml": ("# é\n" + _sweep(GRID)).encode("latin-1")},
     ["sweep", "IN/w.toml"], ["w.toml", "UTF-8"]),
    ("sweep-grid-and-cases", {"w.toml": _sweep(GRID + "[[cases]]\nspeed_kmh = 200.0\n"
                                               "wind_speed_ms = 0.0\n")},
     ["sweep", "IN/w.toml"], ["grid", "exactly one"]),
    ("sweep-empty-speeds", {"w.toml": _sweep(GRID.replace("[200.0]", "[]"))},
     ["sweep", "IN/w.toml"], ["grid.speed_kmh", "empty"]),
    ("sweep-speed-absurd", {"w.toml": _sweep(GRID.replace("[200.0]", "[2000.0]"))},
     ["sweep", "IN/w.toml"], ["w.toml", "run.speed_kmh", "record"]),
    ("sweep-base-catenary", {"line.toml": LN5.read_text().replace("count = 20", "count = 0"),
                             "b.toml": _scenario(catenary='"IN/line.toml"').replace("spans = 4\n",
                                                                                 ""),
                             "w.toml": 'base = "b.toml"\n' + GRID},
     ["sweep", "IN/w.toml"], ["w.toml", "b.toml", "catenary.name", "line.toml", "spans.count"]),
    ("sweep-tcp-remote", {}, ["sweep", str(DEMO), "--scheduler", "tcp://192.0.2.1:8786"],
     ["--scheduler", "tls://", "--allow-insecure-tcp"]),
    ("sweep-tcp-no-scheme", {}, ["sweep", str(DEMO), "--scheduler", "192.0.2.7:8786"],
     ["--scheduler", "loopback"]),
    ("sweep-tls-flag-on-tcp", {"c.pem": "x"}, ["sweep", str(DEMO), "--scheduler",
                                               "tcp://127.0.0.1:1", "--tls-cert", "IN/c.pem"],
     ["--tls-cert", "tls://"]),
    ("sweep-tls-missing-ca", {}, ["sweep", str(DEMO), "--scheduler", "tls://127.0.0.1:1",
                                  "--tls-ca-file", "IN/none.pem"], ["--tls-ca-file", "no such"]),
    # --- output destinations
    ("out-under-file", {"f": "x"}, ["run", "en50318_300", "--out", "IN/f/run"],
     ["--out", "is a file"]),
    ("out-is-file", {"f": "x"}, ["run", "en50318_300", "--out", "IN/f"], ["--out", "is a file"]),
    ("out-empty", {}, ["run", "en50318_300", "--out", ""], ["--out", "empty"]),
    ("out-name-too-long", {}, ["run", "en50318_300", "--out", "OUT/" + "n" * 300],
     ["--out", "limit"]),
    ("out-foreign-folder", {"o/notes.txt": "mine"}, ["run", "en50318_300", "--out", "IN/o"],
     ["--out", "notes.txt", "not a pancat run folder"]),
    ("out-cwd", {}, ["run", "en50318_300", "--out", "."], ["--out", "working directory"]),
    ("rerun-suffix", {}, ["run", "en50318_300", "--rerun", "OUT.txt"], ["--rerun", ".rrd"]),
    ("rerun-under-file", {"f": "x"}, ["run", "en50318_300", "--rerun", "IN/f/r.rrd"],
     ["--rerun", "is a file"]),
    ("rerun-is-folder", {"r.rrd/x": "x"}, ["run", "en50318_300", "--rerun", "IN/r.rrd"],
     ["--rerun", "folder"]),
    ("study-out-file", {"f": "x"}, ["study", "pombo2009", "--out", "IN/f"], ["--out", "file"]),
    ("wind-out-under-file", {"f": "x"}, ["wind", "pombo2009_d", "--out", "IN/f/w"],
     ["--out", "is a file"]),
    ("model-out-under-file", {"f": "x"}, ["model", "check", "cx", "--out", "IN/f/m"],
     ["--out", "is a file"]),
    ("validate-out-empty", {}, ["validate", "en50318", "--out", ""], ["--out", "empty"]),
    ("sweep-out-file", {"f": "x"}, ["sweep", str(DEMO), "--out", "IN/f"], ["--out", "file"]),
    ("sweep-out-name-too-long", {}, ["sweep", str(DEMO), "--out", "OUT/" + "s" * 300],
     ["--out", "limit"]),
    # --- tension lengths and overlaps
    ("ov-never-equal-height", _overlap("rise_m = [0.5, 0.0, 0.0, 0.0]",
                                       "rise_m = [0.5, 0.2, 0.0, 0.0]"),
     ["run", "IN/s.toml"], ["c.toml", "tension_lengths.rise_m", "equal height"]),
    ("ov-rise-count", _overlap("rise_m = [0.5, 0.0, 0.0, 0.0]", "rise_m = [0.5, 0.0]"),
     ["run", "IN/s.toml"], ["c.toml", "tension_lengths.rise_m", "overlap_spans + 1"]),
    ("ov-spans-sum", _overlap("spans = [12, 11]", "spans = [12, 12]"),
     ["run", "IN/s.toml"], ["c.toml", "tension_lengths.spans", "spans.count"]),
    ("ov-length-too-short", _overlap("spans = [12, 11]\n", "spans = [3, 20]\n"),
     ["run", "IN/s.toml"], ["c.toml", "tension_lengths.spans", "at least 4"]),
    ("ov-line-ends", _overlap('line_ends = "pinned"', 'line_ends = "supported"'),
     ["run", "IN/s.toml"], ["c.toml", "supports.line_ends", "pinned"]),
    ("ov-wires-off-the-strip", _overlap("lateral_distance_m = 0.2", "lateral_distance_m = 0.8"),
     ["run", "IN/s.toml"], ["c.toml", "tension_lengths.lateral_distance_m", "half-length"]),
    ("ov-stagger-off-the-strip", _overlap("stagger_m = [0.2, -0.2]", "stagger_m = [0.4, -0.4]"),
     ["run", "IN/s.toml"], ["c.toml", "geometry.stagger_m", "half-length"]),
    ("ov-start-in-overlap", _overlap(), ["run", "IN/s.toml", "--set", "run.start_m=500.0"],
     ["s.toml", "run.start_m", "before the first overlap"]),
    ("ov-spans-override", _overlap(), ["run", "IN/s.toml", "--set", "catenary.spans=10"],
     ["s.toml", "catenary.spans", "tension lengths"]),
    ("ov-curved-track", _overlap(scenario='[[track.segments]]\nkind = "straight"\n'
                                          'length_m = 2000.0\n'),
     ["run", "IN/s.toml"], ["s.toml", "track", "tension lengths"]),
    # --- validation settings
    ("validate-model-parameter", {}, ["validate", "en50318", "--set", "catenary.spans=3"],
     ["catenary.spans", "EN 50318"]),
    ("validate-dt-outside", {}, ["validate", "en50318", "--set", "run.dt_s=0.005"],
     ["run.dt_s", "validated range"]),
    ("validate-element-outside", {}, ["validate", "en50318", "--set",
                                      "catenary.element_size_m=1.0"],
     ["catenary.element_size_m", "validated range"]),
]


def _materialise(tmp_path: Path, files: dict, argv: list[str]) -> tuple[list[str], Path]:
    src, out = tmp_path / "in", tmp_path / "out"
    src.mkdir()
    for name, content in files.items():
        path = src / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content.replace("IN/", f"{src}/"), encoding="utf-8")
    args = [a.replace("IN/", f"{src}/").replace("OUT", str(out)) for a in argv]
    if "--out" not in args and args[0] in ("run", "study", "validate", "wind", "sweep"):
        args += ["--out", str(out)]
    return args, out


def _snapshot(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


@pytest.mark.parametrize(("files", "argv", "words"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input_exit_2_one_line_nothing_written(files, argv, words, tmp_path, capsys,
                                                   monkeypatch):
    args, out = _materialise(tmp_path, files, argv)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    before = _snapshot(tmp_path)
    code = main(args)
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert code == 2, (code, captured.err)
    assert len(err) == 1, err
    assert "Traceback" not in captured.err
    line = err[0]
    assert line.startswith("pancat: error: ")
    for w in words:
        assert w in line, (w, line)
    assert _snapshot(tmp_path) == before  # nothing written: no out folder, no log, no tmp


def test_at_least_sixty_distinct_bad_inputs():
    assert len({c[0] for c in CASES}) == len(CASES) >= 60


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_destination(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert main(["run", "en50318_300", "--out", str(locked / "run")]) == 2
        assert "permission" in capsys.readouterr().err
    finally:
        locked.chmod(0o755)


def test_unwritable_destination_as_root_is_caught_by_access(tmp_path, capsys, monkeypatch):
    """Where the test runs as root (who may write anywhere), os.access is patched."""
    from pancat import outputs

    locked = tmp_path / "locked"
    locked.mkdir()
    real = os.access
    monkeypatch.setattr(outputs.os, "access",
                        lambda p, mode: False if Path(p) == locked else real(p, mode))
    assert main(["run", "en50318_300", "--out", str(locked / "run")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no permission" in err[0]
    assert not (locked / "run").exists()


@pytest.mark.parametrize("argv", [
    ["run", "en50318_300", "--set", "wind.bogus=1"],
    ["sweep", str(DEMO), "--scheduler", "tcp://192.0.2.1:8786"],
    ["model", "check", "/nonexistent.xml"],
])
def test_bad_input_through_the_installed_entry_point(argv, tmp_path):
    exe = Path(sys.executable).with_name("pancat")
    cmd = [str(exe)] if exe.is_file() else [sys.executable, "-c",
                                            "import sys; from pancat.cli import main; "
                                            "sys.exit(main())"]
    if argv[0] != "model":
        argv = [*argv, "--out", str(tmp_path / "out")]
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    proc = subprocess.run([*cmd, *argv], capture_output=True, text=True, cwd=tmp_path,
                          env=env, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == []
