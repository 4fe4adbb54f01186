"""FE step per ensemble member: this tree against another commit, alternating (A/B).

    python benchmarks/bench_ensemble_ab.py [--base 810c240] [--rounds 3] [--sizes 1 4 16]
        [--json PATH]

For each case (EN 50318 en50318_2002 at h = 0.5 m, vertical; the Pombo (d) size, ln5 20
spans at h = 1 m, both planes) and ensemble size N, the two codes run one after the other
in their own subprocesses (PYTHONPATH = the tree, one BLAS thread), `--rounds` times, and
the best time per member of each is kept: the same moving contact loads as
`bench_kernels.py` (its `ensemble_step_s`), whose driver both codes import from this
tree's `benchmarks/`. The default base is the commit before the members' substitutions
ran in pairs; the base tree is a ``git worktree`` in build/ab_<commit>, made if missing.
The N = 1 rows run the same one-member code in both trees: their ratio is the machine's
noise during the run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from _report import ROOT, add_json_option, child_env, commit_tree, write_report

DEFAULT_BASE = "810c240"
CHILD = r"""
import json, sys
sys.path.insert(0, {bench!r})
import bench_kernels as bk
case, n = sys.argv[1], int(sys.argv[2])
model = bk.model_of(case)
t = bk.ensemble_step_s(model, n, max(600 // n, 20), max(300 // n, 10), 3) / n
print(json.dumps(t))
"""


def member_step_us(tree: Path, case: str, n: int) -> float:
    """FE step per member [us] of an ensemble of n in the code of `tree`."""
    env = child_env(tree)
    code = CHILD.format(bench=str(ROOT / "benchmarks"))
    proc = subprocess.run([sys.executable, "-c", code, case, str(n)], env=env,
                          capture_output=True, text=True, cwd=tree)
    if proc.returncode != 0:
        raise RuntimeError(f"{tree}: {case} N={n} failed:\n{proc.stderr[-2000:]}")
    return float(json.loads(proc.stdout.strip().splitlines()[-1])) * 1e6


def main(argv: list[str] | None = None) -> int:
    ap = add_json_option(argparse.ArgumentParser(description=__doc__.splitlines()[0]))
    ap.add_argument("--base", default=DEFAULT_BASE, help="commit to compare with")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 4, 16])
    args = ap.parse_args(argv)
    trees = {args.base: commit_tree(args.base), "this tree": ROOT}
    best: dict[tuple[str, int, str], float] = {}
    for _ in range(args.rounds):
        for case in ("en50318", "pombo"):
            for n in args.sizes:
                for label, tree in trees.items():
                    t = member_step_us(tree, case, n)
                    key = (case, n, label)
                    best[key] = min(best.get(key, float("inf")), t)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; "
          f"best of {args.rounds} alternating rounds, us per member and step")
    rows = []
    for case in ("en50318", "pombo"):
        for n in args.sizes:
            a, b = best[(case, n, args.base)], best[(case, n, "this tree")]
            print(f"{case:8s} N = {n:3d}: {args.base} {a:7.1f}  this tree {b:7.1f}  "
                  f"ratio {a / b:5.2f}")
            rows.append({"case": f"{case} N={n}", "value": round(b, 1), "unit": "us/member",
                         "note": f"{args.base}: {a:.1f} us/member, ratio {a / b:.2f}"})
    write_report(args.json, "bench_ensemble_ab",
                 f"FE step per ensemble member, this tree against {args.base} (A/B)", rows)
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "benchmarks"))
    raise SystemExit(main())
