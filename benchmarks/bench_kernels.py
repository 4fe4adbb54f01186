"""FE step of the compiled kernels, one member and ensembles, against f8c596e and bounds.

    PYTHONPATH=. OMP_NUM_THREADS=1 python benchmarks/bench_kernels.py [--quick]

Prints side by side, in one run on this machine:
- the FE step per member (set the contact loads + step) of the EN 50318 validated mesh
  (en50318_2002, h = 0.5 m, vertical) and of the Pombo size (ln5 as packaged in
  pancat/scenarios/pombo2009_d.toml: 20 spans, h = 1 m, both planes): the code before the
  kernels (commit f8c596e, its `CatenaryIntegrator.step` run in a subprocess from a
  ``git worktree`` checkout in build/base_kernels), today's LAPACK path kept as the
  reference (``path="reference"``, same process), the kernel path for one member and
  ensembles of 4, 16 and 64;
- the latency bound of one member (the substitution recurrences: 2 n rows, each one
  multiply and one subtract on the dependent chain, the chain's latency measured here) and
  the throughput bounds of ensembles (flops per member per step over the measured
  vector FMA throughput; bytes per member per step over the measured streaming bandwidth
  of a NumPy copy), and how far each measured time is from them;
- the memory of an ensemble of 16 Pombo-size members (FE state, shared factor and mass
  rows, slack-dropper windows).
Every load is a moving contact force at 300 km/h (vertical 150 N +- 50 N at 5 Hz; lateral
20 N in the Pombo case), different per member; slack droppers on, as the files say. The
machine may be loaded by parallel work: compare the ratios, not the absolute times.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
from _report import BASE_COMMIT, ROOT, child_env, commit_tree

BASE_DIR = ROOT / "build" / "base_kernels"
SPEED = 300.0 / 3.6
DT = 1e-3

_DRIVER = '''
import sys, time, json
import numpy as np
from pancat.catenary import CatenaryIntegrator, build_model, load_catenary
from pancat.config import load_scenario
from pancat.coupling.setup import build_catenary

DT, SPEED = 1e-3, 300.0 / 3.6

def model_of(case):
    if case == "en50318":
        return build_model(load_catenary("en50318_2002"), element_size_m=0.5)
    return build_catenary(load_scenario("pombo2009_d"), "both")

def run(case, steps, warm, rounds, path=None):
    model = model_of(case)
    kw = {} if path is None else {"path": path}
    cat = CatenaryIntegrator(model, dt=DT, **kw)
    lateral = model.lateral is not None
    x0 = float(model.geometry.station_x[0]) + 70.0
    best = 1e9
    i = 0
    for r in range(rounds + 1):
        n = warm if r == 0 else steps
        t0 = time.perf_counter()
        for _ in range(n):
            t = i * DT
            fz = 150.0 + 50.0 * np.sin(2 * np.pi * 5.0 * t)
            cat.set_point_loads([x0 + SPEED * t], [fz], [20.0] if lateral else None)
            cat.step()
            i += 1
        if r:
            best = min(best, (time.perf_counter() - t0) / n)
    return best, model.n_dof

print(json.dumps(run(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]))))
'''


# ------------------------------------------------------------------ machine
def chain_latency_s() -> float:
    """Latency of one multiply + subtract on a dependent chain [s] (the recurrence's row)."""
    from pancat.kernels import njit

    @njit(cache=False)
    def chain(n, a, b):
        x = 1.0
        for _ in range(n):
            x = b - a * x
        return x

    chain(10, 0.5, 0.25)
    best = 1e9
    for _ in range(5):
        t = time.perf_counter()
        chain(20_000_000, 0.5, 0.25)
        best = min(best, (time.perf_counter() - t) / 20_000_000)
    return best


def fma_throughput_flops() -> float:
    """Vector multiply-add throughput of numba code on L1-resident data [flop/s]."""
    from pancat.kernels import njit

    @njit(cache=False)
    def axpy(reps, a, x, y):
        for _ in range(reps):
            for i in range(x.size):
                y[i] = y[i] + a * x[i]

    x, y = np.ones(512), np.zeros(512)
    axpy(1, 1e-9, x, y)
    best = 1e9
    for _ in range(5):
        t = time.perf_counter()
        axpy(20000, 1e-9, x, y)
        best = min(best, (time.perf_counter() - t) / (20000 * 512 * 2))
    return 1.0 / best


def stream_bandwidth(nbytes: int) -> float:
    """Streaming bandwidth of a NumPy copy of nbytes [B/s] (read + write counted)."""
    a = np.ones(nbytes // 8)
    b = np.empty_like(a)
    np.copyto(b, a)
    best = 1e9
    for _ in range(5):
        t = time.perf_counter()
        np.copyto(b, a)
        best = min(best, time.perf_counter() - t)
    return 2 * a.nbytes / best


# ------------------------------------------------------------------ cases
def model_of(case: str):
    from pancat.catenary import build_model, load_catenary
    from pancat.config import load_scenario
    from pancat.coupling.setup import build_catenary

    if case == "en50318":
        return build_model(load_catenary("en50318_2002"), element_size_m=0.5)
    return build_catenary(load_scenario("pombo2009_d"), "both")


def ensemble_step_s(model, n_members: int, steps: int, warm: int, rounds: int) -> float:
    """Best time of (set_contact_loads + step) of an ensemble [s per step]."""
    from pancat.catenary.ensemble import EnsembleIntegrator

    ens = EnsembleIntegrator(model, DT, [None] * n_members)
    lateral = model.lateral is not None
    x0 = float(model.geometry.station_x[0]) + 70.0 + 3.0 * np.arange(n_members)[:, None]
    speed = SPEED * (1.0 + 0.01 * np.arange(n_members)[:, None])
    fy = np.full((n_members, 1), 20.0) if lateral else None
    best, i = 1e9, 0
    for r in range(rounds + 1):
        n = warm if r == 0 else steps
        t0 = time.perf_counter()
        for _ in range(n):
            t = i * DT
            fz = 150.0 + 50.0 * np.sin(2 * np.pi * 5.0 * t + np.arange(n_members)[:, None])
            ens.set_contact_loads(x0 + speed * t, fz, fy)
            ens.step()
            i += 1
        if r:
            best = min(best, (time.perf_counter() - t0) / n)
    return best


def base_step_s(case: str, steps: int, warm: int, rounds: int) -> float | None:
    """The f8c596e CatenaryIntegrator in a subprocess [s per step] (None if unavailable)."""
    try:
        commit_tree(BASE_COMMIT, BASE_DIR)
    except RuntimeError as exc:
        print(f"  ({exc})")
        return None
    env = child_env(BASE_DIR)
    done = subprocess.run([sys.executable, "-c", _DRIVER, case, str(steps), str(warm),
                           str(rounds)], capture_output=True, text=True, env=env,
                          cwd=str(BASE_DIR))
    if done.returncode != 0:
        print(f"  (base run failed: {done.stderr.strip().splitlines()[-1]})")
        return None
    return float(eval(done.stdout.strip())[0])  # noqa: S307 - our own JSON list


def reference_step_s(case: str, steps: int, warm: int, rounds: int) -> float:
    """Today's LAPACK path (path="reference") in this process [s per step]."""
    ns: dict = {}
    exec(_DRIVER.split("print(json")[0], ns)  # noqa: S102 - the same driver as the base
    return ns["run"](case, steps, warm, rounds, "reference")[0]


def work_per_member(model) -> tuple[float, float]:
    """(flops, bytes) of one member's FE step on the kernel path (see module docstring).

    Per row and member: history 5 flops, mass product 2 (2 kd + 1) - 1, load 1, scaling 1,
    two substitutions 2 kd + 1 each, update 17 (+3 for HHT). Memory per row and member:
    forward sweep reads u, v, a, f and writes w, y; the backward sweep reads y, u, v, a and
    writes them back: 14 doubles (w re-read from cache). The shared factor and mass rows
    (3 (kd + 1) doubles per row) are amortised over the members and left out.
    """
    flops = bytes_ = 0.0
    for p in (model.vertical, model.lateral):
        if p is None:
            continue
        kd = max(p.mass_band.shape[0], p.stiffness_band.shape[0]) - 1
        per_row = 5 + 2 * (2 * kd + 1) - 1 + 2 + 2 * (2 * kd + 1) + 17
        flops += per_row * p.n_dof
        bytes_ += 14 * 8 * p.n_dof
    return flops, bytes_


def ensemble_memory(model, n_members: int) -> dict:
    """Bytes of an ensemble's FE state, shared factor/mass rows and slack windows."""
    from pancat.catenary.ensemble import EnsembleIntegrator

    ens = EnsembleIntegrator(model, DT, [None] * n_members)
    state = shared = 0
    for kp in ens.kplanes.values():
        state += sum(a.nbytes for a in (kp.u, kp.v, kp.a, kp.f, kp.fp, kp.y, kp.w,
                                        kp.pl_dof, kp.pl_val, kp.pl_save, kp.slack, kp.q))
        shared += kp.lf.nbytes + kp.lb.nbytes + kp.md.nbytes \
            + kp.stepper.factor.factor.nbytes + kp.stepper.m_band.nbytes
    state += sum(d[3].nbytes for d in ens._dist.values())
    slack = 0
    if ens.slack_droppers is not None:
        slack = sum(a.nbytes for a in ens._win) + ens.slack_droppers.g.nbytes
    return {"state": state, "shared": shared, "slack": slack}


def main(quick: bool = False) -> None:
    from pancat.kernels import caching_enabled, kernel_path

    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} "
          f"(parallel work: compare ratios); kernel path: {kernel_path('auto')}, "
          f"numba cache: {caching_enabled()}")
    lat = chain_latency_s()
    fma = fma_throughput_flops()
    bw_big = stream_bandwidth(256 << 20)
    print(f"measured: multiply+subtract chain {lat * 1e9:.2f} ns per row, vector multiply-add "
          f"{fma / 1e9:.1f} Gflop/s, NumPy copy {bw_big / 1e9:.1f} GB/s (256 MB)")
    steps, warm, rounds = (200, 100, 2) if quick else (600, 300, 3)
    sizes = (1, 4, 16, 64)
    for case, title in (("en50318", "EN 50318 en50318_2002, h = 0.5 m, vertical"),
                        ("pombo", "Pombo (d) size: ln5 20 spans, h = 1 m, both planes")):
        model = model_of(case)
        n_rows = model.vertical.n_dof + (model.lateral.n_dof if model.lateral else 0)
        flops, nbytes = work_per_member(model)
        print(f"\n{title}: {n_rows} DOF in total, {flops / 1e3:.0f} kflop and "
              f"{nbytes / 1e3:.0f} kB per member per step")
        base = base_step_s(case, steps, warm, rounds)
        ref = reference_step_s(case, steps, warm, rounds)
        latency_bound = 2 * n_rows * lat
        print(f"  {'':34s} {'us/member':>10s} {'vs f8c596e':>11s} {'vs LAPACK':>10s} "
              f"{'bound us':>9s} {'x bound':>8s}")
        if base is not None:
            print(f"  {'f8c596e CatenaryIntegrator (subproc)':34s} {base * 1e6:10.1f}")
        print(f"  {'LAPACK reference path (this code)':34s} {ref * 1e6:10.1f} "
              f"{(base or np.nan) / ref:11.2f}")
        for n_members in sizes:
            n_steps = max(steps // n_members, 20)
            t = ensemble_step_s(model, n_members, n_steps, max(warm // n_members, 10),
                                rounds) / n_members
            if n_members == 1:
                bound, what = latency_bound, "latency"
            else:
                bw = stream_bandwidth(int(min(max(nbytes * n_members, 8 << 20), 256 << 20)))
                bound = max(flops / fma, nbytes / bw)
                what = "flops" if flops / fma >= nbytes / bw else "bandwidth"
            label = f"kernel, ensemble of {n_members}"
            print(f"  {label:34s} {t * 1e6:10.1f} {(base or np.nan) / t:11.2f} "
                  f"{ref / t:10.2f} {bound * 1e6:9.1f} {t / bound:8.1f}  ({what} bound)")
    mem = ensemble_memory(model_of("pombo"), 16)
    total = sum(mem.values())
    print(f"\nmemory of an ensemble of 16 Pombo-size members: FE state {mem['state'] / 1e6:.1f} "
          f"MB, shared factor and mass rows {mem['shared'] / 1e6:.1f} MB, slack windows "
          f"{mem['slack'] / 1e6:.1f} MB: {total / 1e6:.1f} MB")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
