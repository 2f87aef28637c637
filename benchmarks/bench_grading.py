"""The corner grading derived from the singularity against the one before it, in one process.

``MeshSizes()`` grades the elements toward the bimaterial corner as
``h ~ s * rho**0.75`` with a floor ``~ s**4`` (the bounds for the P2 force's
full order at the bonded-punch singularity, alpha = 1/2: see
:class:`bondcontact.fem.sizing.MeshSizes`); the law before it was
``h ~ s * rho**0.5``, floor ``~ s**2`` (``MeshSizes(corner_exponent=0.5,
floor_power=2.0)``, the same code).  For each geometry of a panel (Rb/Rp 0.05,
0.3, 1 x Lc/Rp 0.001, 0.0173, 0.3 and the atlas's nine Ep/Eb, nu = 0.25) and
each load this solves the atlas's sweep (one geometry, nine moduli, rtol 1e-3)
with each law, alternating, and prints the CPU seconds, the most levels a
ladder needed, the ladders that did not converge, and the largest difference
between the two answers over their summed estimates (``<= 1``: they agree
within their estimates).  Then the hardest paper case (Rb/Rp 0.05, Ep/Eb 0.2,
issue 13's goal: <= 0.5 s) with each law, median of ``--repeat`` runs.

``--compare layer`` measures the thin bond's structured layer the same way:
``MeshSizes()`` against ``MeshSizes(layer_columns=False)``, the isotropic
layer before it (elements the size of the local half-thickness all along the
bond); ``--partner 2`` runs the panel on unequal pairs (Rj/Ri = 2, the full
pair's model).

    .venv/bin/python benchmarks/bench_grading.py                      # normal and bending, ~10 min
    .venv/bin/python benchmarks/bench_grading.py --loads normal,torsion,bending,shear
    .venv/bin/python benchmarks/bench_grading.py --compare layer --loads normal,torsion,bending,shear
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import axisymmetric_pair, fourier_pair
from bondcontact.fem import fourier_moduli as fm
from bondcontact.fem.result import ConvergenceError
from bondcontact.fem.sizing import MeshSizes

#: each comparison: (the law before, the law after), named by what changed
COMPARISONS = {
    "grading": {"before": MeshSizes(corner_exponent=0.5, floor_power=2.0), "graded": MeshSizes()},
    "layer": {"before": MeshSizes(layer_columns=False), "graded": MeshSizes()},
}
LAWS = COMPARISONS["grading"]
MODULI = [0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0]
PANEL = [(lam, gap) for lam in (0.05, 0.3, 1.0) for gap in (0.001, 0.0173, 0.3)]


def sweep(load: str, lam: float, gap: float, law: MeshSizes, partner: float = 1.0):
    cases = [BondedPair(bond_radius_ratio=lam, modulus_ratio=m, gap_ratio=gap, poisson=0.25, poisson_bond=0.25,
                        partner_radius_ratio=partner) for m in MODULI]
    ax.LEVELS.clear()
    t = time.process_time()
    pair = partner != 1.0
    if load == "normal":
        out = (axisymmetric_pair if pair else ax).solve_cases(cases, sizes=law, errors="return")
    else:
        out = (fourier_pair if pair else fm).solve_cases(cases, load, sizes=law, errors="return")
    cpu = time.process_time() - t
    results = [r.result if isinstance(r, ConvergenceError) else r for r in out]
    failed = sum(isinstance(r, ConvergenceError) for r in out)
    values = [math.nan if isinstance(r, ConvergenceError) else r.stiffness for r in out]
    return cpu, failed, max(len(r.levels) for r in results), values, [r.estimated_rel_error for r in results]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", default="normal,bending")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--compare", choices=sorted(COMPARISONS), default="grading")
    ap.add_argument("--partner", type=float, default=1.0, help="Rj/Ri of the panel's pairs (default 1)")
    args = ap.parse_args(argv)
    global LAWS
    LAWS = COMPARISONS[args.compare]
    ax.solve(BondedPair(0.5, 2.0))  # imports and gmsh's start-up outside the clocks
    totals = {name: 0.0 for name in LAWS}
    failures = {name: 0 for name in LAWS}
    worst = 0.0
    print(f"{'load':<8} {'Rb/Rp':>5} {'Lc/Rp':>6} | {'before: CPU s':>13} {'levels':>6} {'failed':>6} | "
          f"{'graded: CPU s':>13} {'levels':>6} {'failed':>6} | {'x':>5} {'diff/est':>8}")
    for load in args.loads.split(","):
        for lam, gap in PANEL:
            got = {name: sweep(load, lam, gap, law, args.partner) for name, law in LAWS.items()}
            (c0, f0, l0, v0, e0), (c1, f1, l1, v1, e1) = got["before"], got["graded"]
            ratio = max((abs(a / b - 1) / (ea + eb) for a, b, ea, eb in zip(v1, v0, e1, e0)
                         if math.isfinite(a) and math.isfinite(b)), default=math.nan)
            worst = max(worst, ratio) if math.isfinite(ratio) else worst
            for name, (c, f, *_rest) in got.items():
                totals[name] += c
                failures[name] += f
            print(f"{load:<8} {lam:5g} {gap:6g} | {c0:13.2f} {l0:6d} {f0:6d} | {c1:13.2f} {l1:6d} {f1:6d} | "
                  f"{c0 / c1:5.2f} {ratio:8.2f}", flush=True)
    print(f"\npanel total: before {totals['before']:.1f} CPU-s ({failures['before']} ladders not converged), graded "
          f"{totals['graded']:.1f} CPU-s ({failures['graded']}): x{totals['before'] / totals['graded']:.2f}; "
          f"largest difference / summed estimates {worst:.2f} (<= 1: within their estimates)")
    hard = BondedPair(0.05, 0.2)
    times = {name: [] for name in LAWS}
    for _ in range(args.repeat):
        for name, law in LAWS.items():
            ax.LEVELS.clear()
            t = time.process_time()
            r = ax.solve(hard, sizes=law)
            times[name].append(time.process_time() - t)
            times[name + " levels"] = (len(r.levels), r.ndofs, r.observed_order)
    for name in LAWS:
        n, dofs, p = times[name + " levels"]
        print(f"hardest paper case ({hard.label()}), {name}: {statistics.median(times[name]):.3f} CPU-s "
              f"(median of {args.repeat}; {n} levels, finest {dofs} dofs, order {p:.2f})   target <= 0.5 s")


if __name__ == "__main__":
    main()
