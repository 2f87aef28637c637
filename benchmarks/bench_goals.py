"""Issue 13's cost goals, each figure beside its target, before (baseline revision) and after in the same run.

Both codes are measured the same way: a fresh worker process per code, one
warm-up solve (gmsh's and OpenCASCADE's start-up, lazy imports), then the timed
runs.  Times are medians; CPU seconds (what one core spends) are printed beside
wall seconds because the machines this runs on are shared, and the load
average is printed with them.  The "before" code is :data:`baseline.BASELINE`
(benchmarks/baseline.py), the code before issue 13.  The "other kernel" column
is this checkout with the 2D meridian built by the CAD kernel that is not
``mesh2d.KERNEL`` (OpenCASCADE while gmsh's built-in kernel is the default), so
the kernel's share is measured in the same run.

    .venv/bin/python benchmarks/bench_goals.py            # every goal, 3 repeats
    .venv/bin/python benchmarks/bench_goals.py --quick    # 1 repeat, fewer cases
    .venv/bin/python benchmarks/bench_goals.py --no-baseline --no-other-kernel

Goals (issue 13): one case at rtol 1e-3 <= 0.08 s (stretch 0.04 s), the hardest
paper case (Rb/Rp = 0.05, Ep/Eb = 0.2) <= 0.5 s, ten moduli on one geometry
<= 1.5 x one case, >= 20 cases/s on 2 cores over a mixed grid, and
``bondcontact --help`` <= 0.3 s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from baseline import BASELINE, run_in_baseline  # noqa: E402

WORKER = r"""
import importlib, json, multiprocessing as mp, statistics, sys, time
job = json.load(sys.stdin)
pkg = job["package"]
case_mod = importlib.import_module(pkg + ".case")
ax = importlib.import_module(pkg + ".fem.axisymmetric")
if job.get("kernel"):
    importlib.import_module(pkg + ".fem.mesh2d").KERNEL = job["kernel"]
Pair = case_mod.BondedPair

def clear():
    if hasattr(ax, "LEVELS"):
        ax.LEVELS.clear()

def timed(f):
    clear()
    w, c = time.perf_counter(), time.process_time()
    out = f()
    return time.perf_counter() - w, time.process_time() - c, out

def sweep(pair, ratios):
    if hasattr(ax, "solve_moduli"):
        return ax.solve_moduli(pair, ratios)
    return [ax.solve(Pair(pair.bond_radius_ratio, m)) for m in ratios]

def chunk(cases, one_thread=False):
    clear()
    c = time.process_time()
    if one_thread:  # as an atlas batch runs (Snakemake sets a job's BLAS threads to its threads, 1)
        from bondcontact.fem.linalg import single_threaded_blas  # OpenBLAS's thread count, whichever package
        with single_threaded_blas():
            return chunk(cases)
    for lam, ratios, section in cases:
        for m in ratios:
            ax.solve(Pair(lam, m), loaded_section=section)
    return len(cases) * len(cases[0][1]), time.process_time() - c


def chunk_one_thread(cases):
    return chunk(cases, one_thread=True)

ax.solve(Pair(0.5, 2.0))  # warm-up
out = {}
R = job["repeat"]
per_case = []
for lam, m in job["cases"]:
    runs = [timed(lambda: ax.solve(Pair(lam, m))) for _ in range(R)]
    per_case.append({"lam": lam, "m": m, "wall": statistics.median(r[0] for r in runs),
                     "cpu": statistics.median(r[1] for r in runs), "levels": len(runs[0][2].levels)})
out["one_case"] = per_case
runs = [timed(lambda: ax.solve(Pair(0.05, 0.2))) for _ in range(R)]
out["hardest"] = {"wall": statistics.median(r[0] for r in runs), "cpu": statistics.median(r[1] for r in runs)}
out["sweep"] = []
for lam in job["sweep_radii"]:
    singles = [timed(lambda m=m: ax.solve(Pair(lam, m))) for m in job["moduli"]]
    runs = [timed(lambda: sweep(Pair(lam, 2.0), job["moduli"])) for _ in range(R)]
    one = [timed(lambda: ax.solve(Pair(lam, 2.0))) for _ in range(R)]
    out["sweep"].append({"lam": lam, "wall": statistics.median(r[0] for r in runs),
                         "cpu": statistics.median(r[1] for r in runs),
                         "one_cpu": statistics.median(r[1] for r in one),
                         "costliest_single_cpu": max(s[1] for s in singles)})
grid = [(lam, job["grid_moduli"], section) for section in ("free", "clamped") for lam in job["grid_radii"]]
chunks = [grid[0::2], grid[1::2]]
t0 = time.perf_counter()
with mp.get_context("fork").Pool(2) as pool:
    done = pool.map(chunk, chunks)
out["throughput"] = {"cases": sum(d[0] for d in done), "wall": time.perf_counter() - t0,
                     "cpu_max": max(d[1] for d in done)}
t0 = time.perf_counter()
with mp.get_context("fork").Pool(2) as pool:
    done = pool.map(chunk_one_thread, chunks)
out["throughput_one_thread"] = {"cases": sum(d[0] for d in done), "wall": time.perf_counter() - t0,
                                "cpu_max": max(d[1] for d in done)}
print(json.dumps(out))
"""


def measure(package: str, payload: dict, baseline: str) -> dict:
    payload = {**payload, "package": package}
    if package == "bondcontact_base":
        return run_in_baseline(WORKER, payload, baseline)
    done = subprocess.run([sys.executable, "-c", WORKER], input=json.dumps(payload), capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(done.stderr[-3000:])
    return json.loads(done.stdout)


def help_time(repeat: int) -> float:
    exe = Path(sys.executable).with_name("bondcontact")
    cmd = [str(exe), "--help"] if exe.exists() else [sys.executable, "-m", "bondcontact.cli", "--help"]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-baseline", action="store_true")
    ap.add_argument("--no-other-kernel", action="store_true", help="skip the run with the other CAD kernel's meridian")
    ap.add_argument("--baseline", default=BASELINE)
    args = ap.parse_args(argv)
    repeat = 1 if args.quick else args.repeat
    radii = [0.2, 0.6, 1.0] if args.quick else [0.2, 0.4, 0.6, 0.8, 1.0]
    payload = {"repeat": repeat, "cases": [(lam, m) for lam in radii for m in (0.5, 2.0, 5.0)],
               "sweep_radii": [0.6] if args.quick else [0.2, 0.6, 1.0],
               "moduli": [round(0.5 * 10 ** (k / 9), 6) for k in range(10)],
               "grid_radii": [0.1, 0.3, 0.5, 0.7, 0.9], "grid_moduli": [0.5, 1.0, 2.0, 5.0]}
    load0 = os.getloadavg()[0]
    new = measure("bondcontact", payload, args.baseline)
    old = None if args.no_baseline else measure("bondcontact_base", payload, args.baseline)
    from bondcontact.fem.mesh2d import KERNEL, KERNELS

    other = next(k for k in KERNELS if k != KERNEL)
    alt = None if args.no_other_kernel else measure("bondcontact", {**payload, "kernel": other}, args.baseline)

    def med(res, key):
        return statistics.median(c[key] for c in res["one_case"])

    rows = []  # (goal, before, other kernel, after, unit, target text, met)

    def add(goal, before, after, unit, target, met, of=None):
        """One row; ``of(result)`` is its figure, taken from the other kernel's run too when there is one."""
        rows.append((goal, before, of(alt) if of and alt else None, after, unit, target, met))

    add("one case, median CPU (rtol 1e-3)", old and med(old, "cpu"), med(new, "cpu"), "s", "<= 0.08 (0.04)",
        med(new, "cpu") <= 0.08, of=lambda r: med(r, "cpu"))
    add("one case, median wall", old and med(old, "wall"), med(new, "wall"), "s", "<= 0.08", med(new, "wall") <= 0.08,
        of=lambda r: med(r, "wall"))
    add("hardest paper case (0.05, 0.2), CPU", old and old["hardest"]["cpu"], new["hardest"]["cpu"], "s", "<= 0.5",
        new["hardest"]["cpu"] <= 0.5, of=lambda r: r["hardest"]["cpu"])
    for k, s in enumerate(new["sweep"]):
        o = old["sweep"][k] if old else None
        add(f"ten moduli / one case (Ep/Eb=2), Rb/Rp={s['lam']:g}", o and o["cpu"] / o["one_cpu"],
            s["cpu"] / s["one_cpu"], "x", "<= 1.5", s["cpu"] / s["one_cpu"] <= 1.5,
            of=lambda r: r["sweep"][k]["cpu"] / r["sweep"][k]["one_cpu"])
        add(f"ten moduli / costliest single, Rb/Rp={s['lam']:g}", o and o["cpu"] / o["costliest_single_cpu"],
            s["cpu"] / s["costliest_single_cpu"], "x", "<= 1.5", s["cpu"] / s["costliest_single_cpu"] <= 1.5,
            of=lambda r: r["sweep"][k]["cpu"] / r["sweep"][k]["costliest_single_cpu"])

    def rate(r, key, run="throughput"):
        return r[run]["cases"] / r[run][key]

    tp, tp_old = rate(new, "wall"), old and rate(old, "wall")
    add(f"throughput, {new['throughput']['cases']} mixed cases, 2 processes", tp_old, tp, "cases/s", ">= 20", tp >= 20,
        of=lambda r: rate(r, "wall"))
    tpc, tpc_old = rate(new, "cpu_max"), old and rate(old, "cpu_max")
    add("  the same, from CPU time (the busier process)", tpc_old, tpc, "cases/s", ">= 20", tpc >= 20,
        of=lambda r: rate(r, "cpu_max"))
    # OpenBLAS's own threads in each of the 2 processes oversubscribe the 2 cores (CHOLMOD's supernodes and the
    # stiffness's product are BLAS calls); an atlas batch runs with one BLAS thread
    tp1, tp1_old = rate(new, "wall", "throughput_one_thread"), old and rate(old, "wall", "throughput_one_thread")
    add("  the same, one BLAS thread per process", tp1_old, tp1, "cases/s", ">= 20", tp1 >= 20,
        of=lambda r: rate(r, "wall", "throughput_one_thread"))
    h = help_time(5 if args.quick else 10)
    add("bondcontact --help, median wall", None, h, "s", "<= 0.3", h <= 0.3)

    print(f"bench_goals: {os.cpu_count()} cores, load average {load0:.1f} at the start, "
          f"{os.getloadavg()[0]:.1f} at the end; medians of {repeat} run(s); before = {args.baseline}; "
          f"kernel {other} = this checkout with gmsh's {other} kernel building the meridian ({KERNEL} otherwise)")
    print(f"{'goal':<48} {'before':>9} {'kernel ' + other:>10} {'after':>9} {'after/before':>12} {other + '/after':>9} "
          f"{'unit':>8}  "
          f"{'target':<15} met")
    for goal, before, o, after, unit, target, met in rows:
        b = f"{before:9.3f}" if before is not None else f"{'-':>9}"
        oc = f"{o:10.3f}" if o is not None else f"{'-':>10}"
        r = f"{after / before:12.3f}" if before else f"{'-':>12}"
        ro = f"{o / after:9.3f}" if o else f"{'-':>9}"
        print(f"{goal:<48} {b} {oc} {after:9.3f} {r} {ro} {unit:>8}  {target:<15} {'yes' if met else 'NO'}")
    print("\nper case (after): " + ", ".join(f"({c['lam']:g}, {c['m']:g}) {c['cpu']:.3f} s/{c['levels']} levels"
                                          for c in new["one_case"]))


if __name__ == "__main__":
    main()
