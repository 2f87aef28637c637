"""An unequal pair's sweeps over Ep/Eb, each load: case by case against shared levels, in one process.

The atlas's unequal pairs (Rj/Ri = 2, 4) are solved with the full-pair model.  Case by case, every modulus
meshes and assembles its own ladder (:func:`bondcontact.fem.loads.fe_stiffness`); the sweep
(:func:`bondcontact.fem.loads.fe_stiffness_moduli`, i.e. :func:`bondcontact.fem.axisymmetric_pair.solve_moduli`)
meshes and assembles each level once per geometry and solves every modulus still refining on it.  Prints the
CPU-s per case of both, interleaved geometry by geometry (median of ``--repeat`` runs), and the largest
difference of value and estimate (the normal load's sweep does the single solve's operations: 0 expected; the
Fourier loads' sweep, :func:`bondcontact.fem.fourier_pair.solve_cases`, factorises assembled parts where the
single solve condenses scaled element matrices: round-off).

    .venv/bin/python benchmarks/bench_pair_sweep.py [--radius-ratios 2,4] [--bond-radius-ratios 0.045,0.27,0.82]
        [--modulus-ratios 0.01,...,100] [--gap-ratio 0.0173] [--repeat 3] [--loads normal,torsion,bending,shear]
"""

import argparse
import math
import os
import statistics
import time

from bondcontact.case import BondedPair
from bondcontact.fem import loads as L
from bondcontact.fem.result import ConvergenceError
from bondcontact.studies.atlas import SCALE

ATLAS_MODULI = "0.01,0.0316,0.1,0.316,1,3.16,10,31.6,100"


def floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def case(rho: float, lam: float, m: float, gap: float) -> BondedPair:
    """An atlas pair: sphere j ``rho`` times as large, the same material (nu = 0.25 throughout)."""
    return BondedPair(bond_radius_ratio=lam, modulus_ratio=m, gap_ratio=gap, poisson=0.25, poisson_bond=0.25,
                      partner_radius_ratio=rho, partner_poisson=0.25, **SCALE)


def values(results) -> list[tuple[float, float]]:
    return [(math.nan, math.nan) if isinstance(r, ConvergenceError) else r for r in results]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radius-ratios", type=floats, default=floats("2,4"))
    ap.add_argument("--bond-radius-ratios", type=floats, default=floats("0.045,0.27,0.82"))
    ap.add_argument("--modulus-ratios", type=floats, default=floats(ATLAS_MODULI))
    ap.add_argument("--gap-ratio", type=float, default=0.0173)
    ap.add_argument("--rtol", type=float, default=1e-3)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--loads", default="normal")
    args = ap.parse_args()
    for load in args.loads.split(","):
        measure(args, load)


def measure(args, load: str) -> None:
    mr, g = args.modulus_ratios, args.gap_ratio
    L.fe_stiffness(case(2.0, 0.5, 1.0, g), load, args.rtol)  # gmsh's and the imports' start-up
    cpu = {"case by case": [], "shared": []}
    worst = worst_est = 0.0
    geometries = [(rho, lam) for rho in args.radius_ratios for lam in args.bond_radius_ratios]
    for _ in range(args.repeat):
        run = {"case by case": 0.0, "shared": 0.0}
        for rho, lam in geometries:
            t = time.process_time()
            one = []
            for m in mr:
                try:
                    one.append(L.fe_stiffness(case(rho, lam, m, g), load, args.rtol))
                except ConvergenceError as exc:
                    one.append(exc)
            run["case by case"] += time.process_time() - t
            t = time.process_time()
            many = L.fe_stiffness_moduli(case(rho, lam, mr[0], g), load, mr, args.rtol)
            run["shared"] += time.process_time() - t
            for (a, ea), (b, eb) in zip(values(one), values(many)):
                if math.isfinite(a) or math.isfinite(b):
                    worst = max(worst, abs(b / a - 1.0))
                    worst_est = max(worst_est, abs(eb / ea - 1.0))
        for name in cpu:
            cpu[name].append(run[name])
    n = len(geometries) * len(mr)
    old, new = (statistics.median(cpu[k]) / n for k in ("case by case", "shared"))
    print(f"load average {os.getloadavg()[0]:.2f}; {n} unequal-pair {load}-load cases "
          f"(Rj/Ri {args.radius_ratios}, Lc/Rp {g}), median of {args.repeat}")
    print(f"CPU-s per case: case by case {old:.3f}, shared levels {new:.3f} (x{old / new:.2f}); "
          f"max relative difference of the values {worst:.1e}, of the estimates {worst_est:.1e}", flush=True)


if __name__ == "__main__":
    main()
