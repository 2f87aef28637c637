"""Is the error estimate safe on a finer ladder?  Sweeps at ladder ratios 0.5 (every solve's), 0.6, 0.7 against a tight reference.

Every FE ladder refines the mesh scale by 0.5 per level and stops when the Richardson estimate (safety factor
3, validated at that ratio: tests/test_axisymmetric.py) and the last change are both below rtol
(:mod:`bondcontact.fem.refinement`).  With 0.5 the finest level is often 10-30 times more accurate than asked,
so a finer ratio would stop nearer rtol and cost less -- if its estimate still bounds the error.  This solves
the atlas's sweeps (:func:`bondcontact.fem.loads.fe_stiffness_cases`; five Ep/Eb x three Poisson pairs) on
corner and middle geometries at rtol 1e-3 and each ``--ratios``, and a reference at rtol 1e-4, ratio 0.5; a
case's estimate holds when ``|v/v_ref - 1| <= est + est_ref``.  Prints per ratio the CPU-s of its sweeps, the
cases whose estimate fails and the worst ``|v/v_ref - 1| / (est + est_ref)``; ``--out`` keeps every value as
JSON lines.  The ratio is passed to the sweeps' ``ratio`` argument (no option of the workflow sets it).

    .venv/bin/python benchmarks/study_ladder_ratio.py                     # Rj/Ri 1, six geometries: ~40 min
    .venv/bin/python benchmarks/study_ladder_ratio.py --geometries 1:0.001 --loads normal   # the worst corner

Measured 2026-12-17 (Rj/Ri 1, 23 geometry-loads x 15 cases, and Rj/Ri 2 at Rb/Ri 0.02, Lc/Ri 0.001): at 0.5
no estimate fails (worst 0.67); at 0.6 one (1.10); at 0.7, 40 of 405, the worst 272 times over at Rb/Rp 1,
Lc/Rp 0.001, Ep/Eb 0.01 (an error of 3.0e-3 where the estimate said 5.6e-6; the largest error 7.1e-3): the
levels are too close for the observed order there.  The sweeps' CPU-s 48.0 / 34.2 / 24.4.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "GOTO_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one BLAS thread, as in an atlas batch

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric, axisymmetric_pair, fourier_moduli, fourier_pair
from bondcontact.fem import loads as L
from bondcontact.fem.result import ConvergenceError
from bondcontact.studies.atlas import SCALE

MODULI = (0.01, 0.1, 1.0, 10.0, 100.0)
PAIRS = ((0.25, 0.25), (0.1, 0.4), (0.4, 0.1))
#: (Rb/Ri, Lc/Ri): the atlas domain's corners, its middle and one more
GEOMETRIES = ((0.02, 0.001), (0.02, 0.3), (1.0, 0.001), (1.0, 0.3), (0.27, 0.0173), (0.09, 0.05))
LOADS = ("normal", "torsion", "bending", "shear")
_SWEEPS = {m: m.solve_cases for m in (axisymmetric, axisymmetric_pair, fourier_pair, fourier_moduli)}


def sweep(cases, load: str, rtol: float, ratio: float) -> tuple[list, float]:
    """The registry's sweep of ``cases`` with every ladder refined by ``ratio``: (results, CPU-s)."""
    for module, function in _SWEEPS.items():
        module.solve_cases = functools.partial(function, ratio=ratio)
    L.clear_caches()
    axisymmetric.LEVELS.clear()
    t = time.process_time()
    try:
        out = L.fe_stiffness_cases(cases, load, rtol)
    finally:
        for module, function in _SWEEPS.items():
            module.solve_cases = function
    return [None if isinstance(x, ConvergenceError) else x for x in out], time.process_time() - t


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ratios", default="0.5,0.6,0.7")
    ap.add_argument("--radius-ratios", default="1")
    ap.add_argument("--geometries", default=",".join(f"{lam:g}:{gap:g}" for lam, gap in GEOMETRIES),
                    help="Rb/Ri:Lc/Ri,...")
    ap.add_argument("--loads", default=",".join(LOADS))
    ap.add_argument("--out", default=None, help="JSON lines of every value")
    args = ap.parse_args(argv)
    ratios = [float(r) for r in args.ratios.split(",")]
    sink = Path(args.out) if args.out else None
    cpu = {r: 0.0 for r in ratios}
    checked, failed, worst = ({r: 0 for r in ratios}, {r: 0 for r in ratios}, {r: (0.0, "") for r in ratios})
    for rho in (float(x) for x in args.radius_ratios.split(",")):
        extra = {"partner_radius_ratio": rho} if rho != 1.0 else {}
        for lam, gap in (tuple(map(float, g.split(":"))) for g in args.geometries.split(",")):
            cases = [BondedPair(bond_radius_ratio=lam, modulus_ratio=m, gap_ratio=gap, poisson=p, poisson_bond=b,
                                **SCALE, **extra) for p, b in PAIRS for m in MODULI]
            for load in args.loads.split(","):
                ref, _ = sweep(cases, load, 1e-4, 0.5)
                for r in ratios:
                    got, t = sweep(cases, load, 1e-3, r)
                    cpu[r] += t
                    for case, a, b in zip(cases, got, ref):
                        if a is None or b is None:
                            continue
                        q = abs(a[0] / b[0] - 1.0) / (a[1] + b[1])
                        checked[r] += 1
                        failed[r] += q > 1.0
                        if q > worst[r][0]:
                            where = f"{case.label()}, {load}: error {abs(a[0] / b[0] - 1):.2e}, estimate {a[1]:.2e}"
                            worst[r] = (q, where)
                    if sink:
                        with sink.open("a") as f:
                            f.write(json.dumps({"radius_ratio": rho, "bond_radius_ratio": lam, "gap_ratio": gap,
                                                "load": load, "ratio": r, "cpu_s": t, "values": got,
                                                "reference": ref}) + "\n")
                print(f"Rj/Ri {rho:g} Rb/Ri {lam:g} Lc/Ri {gap:g} {load}: done", flush=True)
    print("ratio  CPU-s  cases  estimates failed  worst |v/v_ref - 1|/(est + est_ref)")
    for r in ratios:
        print(f"{r:5g} {cpu[r]:7.1f} {checked[r]:6d} {failed[r]:17d}  {worst[r][0]:.2f}  {worst[r][1]}")


if __name__ == "__main__":
    main()
