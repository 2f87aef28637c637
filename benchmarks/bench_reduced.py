"""An atlas job with and without the certified reduced basis of its large levels (bondcontact.fem.reduced), in
one process, alternating, medians of ``--repeat`` runs: CPU-s per case of each load, the ratio, and the
largest difference between the two runs' values relative to the larger of their estimated errors (it must
stay below 1: the basis's bound is at most rtol/100 and is added to the estimate; a ladder may stop one
level earlier or later, which moves a value within its estimate).

    .venv/bin/python benchmarks/bench_reduced.py [--bond-radius-ratio 0.27] [--gap-ratio 0.0173]
        [--loads normal,torsion,bending,shear] [--radius-ratio 1] [--repeat 1]
"""

import argparse
import statistics
import time

import numpy as np

from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import reduced
from bondcontact.studies.atlas import AtlasGrid, Job, solve_job

MODULI = (0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0)
PAIRS = ((0.1, 0.1), (0.2, 0.2), (0.25, 0.25), (0.3, 0.3), (0.4, 0.4), (0.2, 0.3), (0.3, 0.2), (0.25, 0.4),
         (0.25, 0.1))  # the default atlas grid's nine Poisson pairs
SYMBOLS = {"normal": "kn", "torsion": "kt", "bending": "kb", "shear": "ks", "coupling": "ksb"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bond-radius-ratio", type=float, default=0.27)
    ap.add_argument("--gap-ratio", type=float, default=0.0173)
    ap.add_argument("--loads", default="normal,torsion,bending,shear")
    ap.add_argument("--radius-ratio", type=float, default=1.0, help="Rj/Ri (1: the half model; else the full pair)")
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    loads = tuple(args.loads.split(","))
    grid = AtlasGrid(bond_radius_ratios=(args.bond_radius_ratio,), modulus_ratios=MODULI,
                     gap_ratios=(args.gap_ratio,), poisson_pairs=PAIRS, radius_ratios=(args.radius_ratio,),
                     loads=loads, rtol=1e-3)
    job = Job(args.gap_ratio, PAIRS, args.radius_ratio)
    cpu: dict = {False: [], True: []}
    values: dict = {}
    for _ in range(args.repeat):
        for on in (False, True):
            reduced.ENABLED = on
            ax.LEVELS.clear()
            t = time.process_time()
            ds = solve_job(job, grid)
            cpu[on].append({load: float(ds.cpu_time.sel(load=load).sum()) for load in loads}
                           | {"all": time.process_time() - t})
            values[on] = ds
    n = len(MODULI) * len(PAIRS)
    print(f"Rj/Ri {args.radius_ratio:g}, Rb/Rp {args.bond_radius_ratio:g}, Lc/Rp {args.gap_ratio:g}: "
          f"{n} cases per load (nine Ep/Eb x nine Poisson pairs), rtol 1e-3; CPU-s per case, medians of "
          f"{args.repeat}: case by case -> reduced basis")
    for load in (*loads, "all"):
        off = statistics.median(r[load] for r in cpu[False]) / n
        on = statistics.median(r[load] for r in cpu[True]) / n
        line = f"  {load:8s} {off:7.3f} -> {on:7.3f}  x{off / on:4.2f}"
        if load in SYMBOLS:
            s = SYMBOLS[load]
            a, b = values[False][s].values, values[True][s].values
            est = np.maximum(values[False][f"{s}_estimated_rel_error"].values,
                             values[True][f"{s}_estimated_rel_error"].values)
            ok = np.isfinite(a) & np.isfinite(b)
            d = np.abs(b[ok] / a[ok] - 1)
            line += f"   largest |difference| {d.max():.1e}, / estimate {np.max(d / est[ok]):.2f}"
            if (~ok).any():
                line += (f" (unconverged: {int((~np.isfinite(a)).sum())} case by case, "
                         f"{int((~np.isfinite(b)).sum())} reduced)")
        print(line)
    print("goal (issue 14): the default atlas grid in <= 3600 CPU-s on 2 cores; see docs/atlas.md")


if __name__ == "__main__":
    main()
