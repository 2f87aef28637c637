"""An atlas job's cost with its Poisson pairs solved apart (one job per pair, as the batches were) and together
(one job per gap and Rj/Ri, every pair on the geometry's shared levels), in one process, and the largest
difference of the values.

Together, each mesh level is meshed, its sparsity pattern built and its strain operators computed once for
all the pairs (only the element matrices are assembled per Poisson ratio).  The normal load's values must be
the same bit for bit; a Fourier load's agree to round-off (its sweep scales assembled matrices).  Prints, per
load, CPU-s per case of both (from the batches' own ``cpu_time``) and their ratio.

    .venv/bin/python benchmarks/bench_atlas_pairs.py [--bond-radius-ratios 0.045,0.27,0.82] [--gap-ratio 0.0173]
        [--pairs 0.1/0.1,0.25/0.25,0.4/0.4] [--loads normal,torsion,bending,shear,coupling] [--radius-ratio 1]
"""

import argparse
import time

import numpy as np

from bondcontact.fem import axisymmetric as ax
from bondcontact.studies.atlas import AtlasGrid, Job, solve_job

MODULI = (0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bond-radius-ratios", default="0.045,0.27,0.82")
    ap.add_argument("--gap-ratio", type=float, default=0.0173)
    ap.add_argument("--pairs", default="0.1/0.1,0.25/0.25,0.4/0.4")
    ap.add_argument("--loads", default="normal,torsion,bending,shear,coupling")
    ap.add_argument("--radius-ratio", type=float, default=1.0, help="Rj/Ri (1: the half model; else the full pair)")
    args = ap.parse_args()
    pairs = tuple(tuple(float(x) for x in p.split("/")) for p in args.pairs.split(","))
    lam = tuple(float(x) for x in args.bond_radius_ratios.split(","))
    loads = tuple(args.loads.split(","))
    grid = AtlasGrid(bond_radius_ratios=lam, modulus_ratios=MODULI, gap_ratios=(args.gap_ratio,),
                     poisson_pairs=pairs, radius_ratios=(args.radius_ratio,), loads=loads, rtol=1e-3)
    solve_job(Job(args.gap_ratio, ((0.25, 0.25),)), AtlasGrid(lam[:1], (1.0,), (args.gap_ratio,), ((0.25, 0.25),),
                                                               (1.0,), ("bending",), 1e-3))  # start-up
    ax.LEVELS.clear()
    t = time.process_time()
    apart = [solve_job(Job(args.gap_ratio, (pair,), args.radius_ratio), grid) for pair in pairs]
    t_apart = time.process_time() - t
    ax.LEVELS.clear()
    t = time.process_time()
    together = solve_job(Job(args.gap_ratio, pairs, args.radius_ratio), grid)
    t_together = time.process_time() - t
    n = len(lam) * len(MODULI) * len(pairs)
    print(f"Rj/Ri {args.radius_ratio:g}, Rb/Rp {args.bond_radius_ratios}, Lc/Rp {args.gap_ratio:g}, nine Ep/Eb, "
          f"Poisson pairs {args.pairs} "
          f"({n} cases per load); CPU-s per case, apart -> together")
    symbols = {"normal": "kn", "torsion": "kt", "bending": "kb", "shear": "ks", "coupling": "ksb"}
    for load in loads:
        old = sum(float(ds.cpu_time.sel(load=load).sum()) for ds in apart) / n
        new = float(together.cpu_time.sel(load=load).sum()) / n
        s = symbols[load]
        a = np.concatenate([ds[s].values.ravel() for ds in apart])
        b = np.concatenate([together[s].isel(poisson_pair=q).values.ravel() for q in range(len(pairs))])
        same = np.array_equal(a, b, equal_nan=True)
        finite = np.isfinite(a) & np.isfinite(b)
        rel = float(np.max(np.abs(b[finite] / a[finite] - 1))) if finite.any() else 0.0
        print(f"  {load:8s} {old:.3f} -> {new:.3f} (x{old / max(new, 1e-9):.2f}); values "
              f"{'identical' if same else f'max relative difference {rel:.1e}'}", flush=True)
    print(f"  all loads: {t_apart / n:.3f} -> {t_together / n:.3f} CPU-s per case (x{t_apart / t_together:.2f})")


if __name__ == "__main__":
    main()
