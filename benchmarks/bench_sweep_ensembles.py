"""Wind at the kernel's pace, Pombo (d) set-up, and sweeps with ensembles, against f8c596e.

    PYTHONPATH=. python benchmarks/bench_sweep_ensembles.py                 # everything
    PYTHONPATH=. python benchmarks/bench_sweep_ensembles.py --part setup    # set-up only
    PYTHONPATH=. python benchmarks/bench_sweep_ensembles.py --part wind     # wind kernel
    PYTHONPATH=. python benchmarks/bench_sweep_ensembles.py --part sweep --cases 48

The code before this round (commit f8c596e) is checked out with
``git worktree add --detach build/base_windk f8c596e`` (once) and timed in a subprocess with
``PYTHONPATH`` set to it; this tree is timed in a subprocess too, so both pay the same
imports. Everything runs side by side in one invocation: on a loaded machine the ratios
count, not the seconds.

Parts:
- setup: `prepare_run(pombo2009_d)` (best of 3 after a warm-up run, which also compiles
  or loads the numba caches), split into catenary build, wind (field, moving point,
  pantograph tables), static start and integrator;
- wind: the wind's cost per step per member: today's `CatenaryWind` (NumPy) +
  `PantographWind.apply`, against the compiled single-run path and `EnsembleWind` for
  ensembles of 1, 4 and 16 members (loads held 2 ms as in both codes: the per-step figure
  is the mean over steps; every path pays the same integrator calls per member, wire
  state and load copies, through a stack of single integrators);
- sweep: cases per hour of a sweep of Pombo-size cases (LN5 20 spans, both planes, CX, wind
  on pantograph and catenary, h = 1 m, dt = 1 ms, `--length-m` of run) on 1 and 2 workers,
  f8c596e against this tree with ensembles off (ensemble_size = 1) and on (the machine's
  default), the local cluster's start and the sweep's reports (its tables and envelope
  figure, drawn once per sweep: seconds of matplotlib) reported apart; with
  ``--rounds N`` the three alternate N times and the fastest of each is kept.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from _report import BASE_COMMIT, ROOT, child_env, commit_tree

BASE_DIR = ROOT / "build" / "base_windk"

SETUP_CHILD = """
import json, time
import pancat.simulation as sim
from pancat.config import load_scenario
import pancat.coupling.wind_coupling as wc

phases = {}
def timed(name, fn):
    def wrap(*a, **k):
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            phases[name] = phases.get(name, 0.0) + time.perf_counter() - t0
    return wrap
sim.build_catenary = timed("catenary_build", sim.build_catenary)
sim.build_pantographs = timed("pantographs", sim.build_pantographs)
sim._wind_hooks = timed("wind_total", sim._wind_hooks)
sim.static_start = timed("static_start", sim.static_start)
sim.CatenaryIntegrator = timed("integrator", sim.CatenaryIntegrator)
wc.scenario_field = timed("wind_field", wc.scenario_field)
wc.pantograph_wind_velocity = timed("wind_moving_point", wc.pantograph_wind_velocity)
s = load_scenario("pombo2009_d")
sim.prepare_run(s)  # warm-up (imports, numba caches)
best = None
for _ in range(3):
    phases.clear()
    t0 = time.perf_counter()
    sim.prepare_run(s)
    total = time.perf_counter() - t0
    if best is None or total < best["total"]:
        best = {"total": total, **phases}
print("JSON" + json.dumps(best))
"""

SWEEP_FILE = """
title = "bench ensembles"
base = "pombo2009_d"
set = ["run.length_m={length}", "analysis.skip_m={skip}", "output.plots=false"]
seeds = {seeds}
{extra}
[grid]
speed_kmh = [250.0, 300.0]
wind_speed_ms = [10.0, 15.0, 20.0]
"""

SWEEP_CHILD = """
import json, sys, time
from pathlib import Path
import pancat.sweep.runner as runner
from contextlib import contextmanager
start = {{}}
inner = runner.dask_client
@contextmanager
def timed_client(*a, **k):
    t0 = time.perf_counter()
    with inner(*a, **k) as c:
        start["cluster_start_s"] = time.perf_counter() - t0
        yield c
runner.dask_client = timed_client
reports = runner.write_reports
def timed_reports(*a, **k):  # the sweep's tables and envelope figure (matplotlib)
    t0 = time.perf_counter()
    try:
        return reports(*a, **k)
    finally:
        start["reports_s"] = start.get("reports_s", 0.0) + time.perf_counter() - t0
runner.write_reports = timed_reports
kw = {kwargs}
t0 = time.perf_counter()
res = runner.run_sweep({sweep!r}, {out!r}, n_workers={workers}, progress=False, **kw)
wall = time.perf_counter() - t0
recs = list(res.records.values())
paths = sorted({{r.get("compute_path", "reference (f8c596e)") for r in recs}})
print("JSON" + json.dumps({{"wall_s": wall, "cases": len(recs), "failed": len(res.failed),
      "groups": [len(g) for g in getattr(res, "groups", [])], "paths": paths, **start}}))
"""


def child(code: str, tree: Path, timeout: float = 7200.0) -> dict:
    """Run `code` with `tree` first on the path; the dict it prints after 'JSON'."""
    env = child_env(tree)
    proc = subprocess.run([sys.executable, "-c", code], cwd=tree, env=env, text=True,
                          capture_output=True, timeout=timeout)
    for line in proc.stdout.splitlines():
        if line.startswith("JSON"):
            return json.loads(line[4:])
    raise RuntimeError(f"child failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}")


def bench_setup(base: Path) -> None:
    before, after = child(SETUP_CHILD, base), child(SETUP_CHILD, ROOT)
    print("\n## Pombo (d) set-up, prepare_run (best of 3) [s]")
    print(f"{'phase':<20}{'f8c596e':>10}{'this tree':>11}{'ratio':>8}")
    for key in ("total", "wind_total", "wind_field", "wind_moving_point", "catenary_build",
                "static_start", "integrator", "pantographs"):
        a, b = before.get(key, float("nan")), after.get(key, float("nan"))
        print(f"{key:<20}{a:>10.3f}{b:>11.3f}{a / b:>8.2f}")
    rest = after["total"] - after["wind_total"]
    print(f"non-wind part of this tree's set-up: {rest:.3f} s "
          f"(catenary build + static start + integrator + pantographs + checks)")


class _IntegratorStack:
    """The ensemble integrator's wind calls over N single integrators (here N times the
    same one), so that every path pays the same integrator-side copies per member."""

    planes = ("vertical", "lateral")

    def __init__(self, cats):
        self.cats = list(cats)

    def wire_state(self, wire, y, z, dy_dt, dz_dt):
        for k, cat in enumerate(self.cats):
            cat.wire_state(wire, y[k], z[k], dy_dt[k], dz_dt[k])

    def set_distributed_loads(self, wire, qz, qy=None):
        for k, cat in enumerate(self.cats):
            cat.set_distributed_loads(wire, qz=qz[k], qy=None if qy is None else qy[k])


def wind_step_costs(steps: int = 2000) -> list[dict]:
    """Wind cost per step per member [us] of the paths (see module docstring)."""
    import time

    from pancat.config import load_scenario
    from pancat.coupling.wind_catenary import CatenaryWind
    from pancat.coupling.wind_ensemble import EnsembleWind
    from pancat.simulation import prepare_run

    prep = prepare_run(load_scenario("pombo2009_d"))
    cat, coupling = prep.loop.catenary, prep.loop.hooks.wind
    model, field = cat.model, coupling.field
    tables = [t for t in coupling.pantographs if t is not None]
    rows = []
    for path in ("reference", "kernel"):
        cw = CatenaryWind(field, model, update_every=2, path=path)
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            for n in range(steps):
                t = 1.0 + n * 1e-3
                for table in tables:
                    table.apply(t)
                cw.apply(cat, t)
            best = min(best, time.perf_counter() - t0)
        what = ("f8c596e: CatenaryWind (NumPy) + PantographWind" if path == "reference"
                else "single run: CatenaryWind (kernel) + PantographWind")
        rows.append({"what": what, "us_per_step_member": best / steps * 1e6})
    n_s = model.geometry.station_x.size
    for n in (1, 4, 16):
        ens = EnsembleWind([coupling] * n, n_s, len(coupling.pantographs), 2, path="kernel")
        stub = _IntegratorStack([cat] * n)
        active = __import__("numpy").ones(n, dtype=bool)
        ens.on_pantographs(0.0)
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            for k in range(steps):
                t = 1.0 + k * 1e-3
                ens.on_pantographs(t)
                ens.on_catenary(t, stub, active)
            best = min(best, time.perf_counter() - t0)
        rows.append({"what": f"EnsembleWind (kernel), {n} member(s)",
                     "us_per_step_member": best / steps / n * 1e6})
    return rows


def bench_wind() -> None:
    print("\n## Wind per step per member [us] (Pombo (d) line, loads held 2 ms)")
    for row in wind_step_costs():
        print(f"{row['what']:<48}{row['us_per_step_member']:>9.1f}")


def bench_sweep(base: Path, n_cases: int, length_m: float, workers: list[int],
                rounds: int = 1) -> None:
    """The sweep of every config on each worker count, the configs alternating `rounds`
    times (the machine's speed drifts over minutes); the fastest round of each is kept."""
    seeds = list(range(1, max(1, n_cases // 6) + 1))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        text = SWEEP_FILE.format(length=length_m, skip=min(50.0, length_m / 3), seeds=seeds,
                                 extra="")
        sweep = tmp / "sweep.toml"
        sweep.write_text(text)
        for w in workers:
            configs = [("f8c596e", base, {}), ("this tree, no ensembles", ROOT,
                                                  {"ensemble_size": 1}),
                       ("this tree, ensembles (auto)", ROOT, {})]
            best: dict[str, dict] = {}
            for rnd in range(max(1, rounds)):
                for name, tree, kw in configs:
                    out = tmp / f"out-{w}-{len(best)}-{rnd}-{len(name)}"
                    r = child(SWEEP_CHILD.format(kwargs=kw, sweep=str(sweep), out=str(out),
                                                 workers=w), tree)
                    compute = r["wall_s"] - r.get("cluster_start_s", 0.0)
                    cases = compute - r.get("reports_s", 0.0)
                    r.update(name=name, workers=w,
                             cases_per_h=r["cases"] / r["wall_s"] * 3600,
                             cases_per_h_no_start=r["cases"] / compute * 3600,
                             cases_per_h_cases_only=r["cases"] / cases * 3600)
                    print(json.dumps(r), flush=True)
                    if name not in best or r["wall_s"] < best[name]["wall_s"]:
                        best[name] = r
            rows.extend(best[name] for name, _, _ in configs)
    print(f"\n## Sweep: {len(seeds) * 6} Pombo-size cases of {length_m:g} m")
    print(f"{'code':<30}{'workers':>8}{'wall s':>9}{'start s':>9}{'reports s':>10}"
          f"{'cases/h':>9}{'(no start)':>11}{'vs base':>9}{'(cases)':>9}{'vs base':>9}"
          "  groups / paths")
    base = {r["workers"]: r for r in rows if r["name"] == "f8c596e"}
    for r in rows:
        b = base[r["workers"]]
        print(f"{r['name']:<30}{r['workers']:>8}{r['wall_s']:>9.1f}"
              f"{r.get('cluster_start_s', float('nan')):>9.1f}"
              f"{r.get('reports_s', float('nan')):>10.1f}{r['cases_per_h']:>9.0f}"
              f"{r['cases_per_h_no_start']:>11.0f}"
              f"{r['cases_per_h_no_start'] / b['cases_per_h_no_start']:>9.2f}"
              f"{r['cases_per_h_cases_only']:>9.0f}"
              f"{r['cases_per_h_cases_only'] / b['cases_per_h_cases_only']:>9.2f}  "
              f"{r['groups'] or '-'} {r['paths']}")
    print("(no start): the cluster's start left out; (cases): the sweep's reports (tables "
          "and the envelope figure, drawn once per sweep) left out too, i.e. the rate of "
          "the cases themselves")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("setup", "wind", "sweep", "all"), default="all")
    ap.add_argument("--cases", type=int, default=48, help="sweep cases (multiple of 6)")
    ap.add_argument("--length-m", type=float, default=100.0, help="run length [m]")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--rounds", type=int, default=1,
                    help="sweep: run the configs alternating this many times, keep the best")
    args = ap.parse_args()
    base = commit_tree(BASE_COMMIT, BASE_DIR) if args.part in ("setup", "sweep", "all") else None
    if args.part in ("setup", "all"):
        bench_setup(base)
    if args.part in ("wind", "all"):
        bench_wind()
    if args.part in ("sweep", "all"):
        bench_sweep(base, args.cases, args.length_m, args.workers, args.rounds)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
