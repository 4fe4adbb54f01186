"""Loop time of the coupled run against the code before the compiled kernels (f8c596e).

    python benchmarks/bench_loop.py [--base-tree build/base_loop] [--repeat 2] [--quick]

Side by side in one run, each case in its own subprocess (PYTHONPATH = the code's tree,
one BLAS thread), alternating base and current code, the best of `--repeat` kept:

(b) EN 50318 at 300 km/h at the validated settings (h = 0.5 m, dt = 1 ms): the loop's
    CPU time per step and as real-time factor (simulated / loop time), with the breakdown
    FE / contact / recording / MuJoCo and loop (from a second, instrumented pass; the
    current code's fused contact pass also writes the record of the contact and the
    supports: counted as contact);
(c) Pombo (d) as packaged (both planes, wind): loop time per step, real-time factor and
    set-up time (building the line, pantograph, wind tables and static start), cold (the
    first run of a process: imports and, for the current code, loading its compiled
    kernels, about 1 s of numba's own start here) and warm (the same set-up again in that
    process, as every later run of a sweep worker, an ensemble or a notebook).

Both codes record what their `run_scenario` records: the base code a `MemoryRecorder` and
a `FileRecorder` (each step recorded twice), the current code its built-in record.
Times are process CPU times (the machine may be shared: CPU time is less disturbed than
wall time by other processes; ratios in one run are what count). The base tree is made
with ``git worktree add <base-tree> f8c596e`` when it is missing.

Targets (issue 10): (b) >= 4x faster than f8c596e and a real-time factor >= 10; (c) loop
>= 3x faster, set-up <= 0.5 s.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

from _report import BASE_COMMIT, ROOT, child_env, commit_tree

DRIVER = textwrap.dedent('''
    import json, sys, tempfile, time
    import numpy as np
    from pancat.config import load_scenario
    from pancat.coupling.setup import record_interval
    import pancat.simulation as sim

    name, overrides, instrument, limit = sys.argv[1], json.loads(sys.argv[2]), \\
        sys.argv[3] == "1", int(sys.argv[4])
    scenario = load_scenario(name, overrides)
    # what `run_scenario` builds: the current code's `prepare_ensemble` (ensemble wind),
    # the base code's `prepare_run`
    new = hasattr(sim, "prepare_ensemble")
    c0, w0 = time.process_time(), time.perf_counter()
    prep = sim.prepare_ensemble([scenario]) if new else sim.prepare_run(scenario)
    setup_cpu, setup_wall = time.process_time() - c0, time.perf_counter() - w0
    if new:
        class _Loop:  # the ensemble loop of one, stepped as the base code's loop
            def __init__(self, ens, n_steps):
                self.ensemble, self.n_steps = ens, n_steps
            def step(self):
                self.ensemble.step()
            def run(self, n):
                self.ensemble.members[0].n_steps = self.ensemble.step_index + n
                return self.ensemble.run()[0]
        loop = _Loop(prep.loop, prep.parts[0].n_steps)
        n_steps = prep.parts[0].n_steps
    else:
        loop, n_steps = prep.loop, prep.n_steps
    n = n_steps if limit <= 0 else min(limit, n_steps)
    recs = []
    if new:
        loop.ensemble.record_interval = record_interval(scenario.run.dt_s)
        loop.ensemble.start_recording(n // loop.ensemble.record_interval + 1)
    else:
        from pancat.recorders import FileRecorder, MemoryRecorder
        interval = record_interval(scenario.run.dt_s)
        recs = [MemoryRecorder(interval), FileRecorder(tempfile.mkdtemp(), interval)]
        for r in recs:
            r.on_start(prep.meta)
    # one step first: the current code binds its compiled kernels at their first call
    # (the instrumentation below must wrap what then runs); both codes do it
    if new:
        loop.step()
    else:
        loop.step(recs)
    n -= 1
    acc = {}
    def wrap(obj, attr, key):
        f = getattr(obj, attr)
        def g(*a, **k):
            t = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                acc[key] = acc.get(key, 0.0) + time.perf_counter() - t
        setattr(obj, attr, g)
    if instrument:
        if new:
            ens = loop.ensemble
            wrap(ens.catenary, "step", "fe")
            for attr in ("contact_wire", "set_contact_loads"):
                wrap(ens.catenary, attr, "contact")
            for attr in ("_strip_world", "_contact_apply"):
                wrap(ens, attr, "contact")
            if getattr(ens, "_pass", None) is not None:
                # the fused pass: read-out, contact, point loads, the supports' record
                wrap(ens, "_pass", "contact")
            wrap(ens, "_record", "recording")
            if ens.wind is not None:
                wrap(ens.wind, "on_pantographs", "wind")
                wrap(ens.wind, "on_catenary", "wind")
        else:
            cat = loop.catenary
            wrap(cat, "step", "fe")
            wrap(cat, "set_point_loads", "contact")
            wrap(loop, "_contact", "contact")
            wrap(loop, "_contact_moving", "contact")
            wrap(loop, "_record", "recording")
            hooks = getattr(loop, "hooks", None)
            for attr in ("on_pantographs", "on_catenary"):
                if hooks is not None and getattr(hooks, attr, None) is not None:
                    wrap(hooks, attr, "wind")
    c0, w0 = time.process_time(), time.perf_counter()
    if new:
        out = loop.run(n)
    else:
        out = loop.run(n, recs)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    # the set-up once more in the same process: imports done and compiled kernels loaded,
    # as for every run after the first in a sweep worker, an ensemble or a notebook
    again = load_scenario(name, overrides)
    c1, w1 = time.process_time(), time.perf_counter()
    prep2 = sim.prepare_ensemble([again]) if new else sim.prepare_run(again)
    setup_warm, setup_warm_wall = time.process_time() - c1, time.perf_counter() - w1
    del prep2
    print(json.dumps({"steps": out.steps, "status": out.status, "cpu_s": cpu, "wall_s": wall,
                      "sim_s": out.simulated_time_s, "setup_cpu_s": setup_cpu,
                      "setup_warm_cpu_s": setup_warm, "setup_warm_wall_s": setup_warm_wall,
                      "setup_wall_s": setup_wall, "parts_s": acc,
                      "path": getattr(loop, "ensemble", None) and
                              loop.ensemble.compute_path}))
''')


def run_case(tree: Path, name: str, overrides: list[str], instrument: bool,
             limit: int = 0) -> dict:
    env = child_env(tree)
    proc = subprocess.run([sys.executable, "-c", DRIVER, name, json.dumps(overrides),
                           "1" if instrument else "0", str(limit)], env=env,
                          capture_output=True, text=True, cwd=tree)
    if proc.returncode != 0:
        raise RuntimeError(f"{tree}: {name} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def best(tree: Path, name: str, overrides: list[str], repeat: int, instrument: bool,
         limit: int = 0) -> dict:
    runs = [run_case(tree, name, overrides, instrument, limit) for _ in range(repeat)]
    return min(runs, key=lambda r: r["cpu_s"])


def breakdown(r: dict) -> dict[str, float]:
    """Per-step parts [us] from an instrumented run, scaled to its CPU time per step."""
    parts = dict(r["parts_s"])
    total = r["wall_s"]
    parts["MuJoCo+loop"] = max(total - sum(parts.values()), 0.0)
    scale = r["cpu_s"] / total / r["steps"] * 1e6
    return {k: v * scale for k, v in parts.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base-tree", type=Path, default=ROOT / "build" / "base_loop")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="3000 steps of each case")
    ap.add_argument("--cases", default="bc", help="which cases: b, c or bc (default)")
    args = ap.parse_args(argv)
    base = commit_tree(BASE_COMMIT, args.base_tree)
    limit = 3000 if args.quick else 0
    trees = {"f8c596e": base, "current": ROOT}
    cases = {k: v for k, v in {"b": ("en50318_300", []), "c": ("pombo2009_d", [])}.items()
             if k in args.cases}
    res: dict = {}
    for key, (name, ov) in cases.items():
        for _ in range(args.repeat):  # alternate the codes: the same load for both
            for label, tree in trees.items():
                r = run_case(tree, name, ov, False, limit)
                prev = res.get((key, label))
                if prev is None or r["cpu_s"] < prev["cpu_s"]:
                    res[(key, label)] = r
                for k in ("setup_cpu_s", "setup_warm_cpu_s", "setup_wall_s",
                          "setup_warm_wall_s"):  # the best of each apart
                    res[(key, label, k)] = min(r[k], res.get((key, label, k), r[k]))
        for label, tree in trees.items():
            res[(key, label, "parts")] = breakdown(best(tree, name, ov, 1, True,
                                                        min(limit or 3000, 3000)))
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} "
          "(shared with other work: CPU times)")
    for key, title in (("b", "(b) EN 50318 300 km/h, h = 0.5 m, dt = 1 ms"),
                       ("c", "(c) Pombo (d) as packaged (both planes, wind)")):
        if key not in cases:
            continue
        print(f"\n{title}")
        old, new = res[(key, "f8c596e")], res[(key, "current")]
        for label, r in (("f8c596e", old), ("current", new)):
            per = r["cpu_s"] / r["steps"] * 1e6
            rtf = r["sim_s"] / r["cpu_s"]
            parts = "  ".join(f"{k} {v:.0f}" for k, v in res[(key, label, "parts")].items())
            print(f"  {label:8s} {per:7.1f} us/step  real-time factor {rtf:5.2f}  "
                  f"set-up {res[(key, label, 'setup_cpu_s')]:.2f} s cold, "
                  f"{res[(key, label, 'setup_warm_cpu_s')]:.2f} s warm "
                  f"(wall {res[(key, label, 'setup_wall_s')]:.2f}, "
                  f"{res[(key, label, 'setup_warm_wall_s')]:.2f})  "
                  f"[{r['status']}, {r['steps']} steps, "
                  f"path {r['path'] or 'reference'}]\n           per step [us]: {parts}")
        ratio = old["cpu_s"] / old["steps"] / (new["cpu_s"] / new["steps"])
        target = 4.0 if key == "b" else 3.0
        print(f"  loop speed-up {ratio:.2f}x (target >= {target:.0f}x)"
              + (f", real-time factor {new['sim_s'] / new['cpu_s']:.1f} (target >= 10)"
                 if key == "b" else
                 f", set-up {_ratio(res, key, 'setup_cpu_s')} faster cold, "
                 f"{_ratio(res, key, 'setup_warm_cpu_s')} warm: "
                 f"{res[(key, 'current', 'setup_warm_cpu_s')]:.2f} s CPU, "
                 f"{res[(key, 'current', 'setup_warm_wall_s')]:.2f} s wall "
                 f"({_ratio(res, key, 'setup_warm_wall_s')}; target <= 0.5 s)"))
    print("\nset-up: CPU time of `prepare_ensemble` (f8c596e: `prepare_run`) of the case, "
          "all threads (wall time in brackets: the wind's two components run in two "
          "threads where two cores are free, `wind.threads`); cold = the first run of a "
          "process (imports and loading the compiled kernels included), warm = the same "
          "set-up again in that process")
    return 0


def _ratio(res: dict, key: str, what: str) -> str:
    return f"{res[(key, 'f8c596e', what)] / res[(key, 'current', what)]:.2f}x"


if __name__ == "__main__":
    sys.exit(main())
