"""The default atlas grid's cost at one Rj/Ri, estimated from a sample of whole geometries solved as its batches do.

Issue 14's goal is the default grid (config/config.yaml's ``atlas:``, 144,585 solves) in <= 30 min on 2 cores,
i.e. <= 3,600 CPU-s. `make atlas` built the whole grid once, at 870f8fe (3,611 CPU-s of solves, 3,923 for the
command; docs/atlas.md, "The default grid built whole"); this estimates it from a sample instead, so that two code
revisions can be set side by side in one run. The packaged unequal atlas shares a geometry's levels among 15 cases,
the default grid among 81 (nine Ep/Eb x nine Poisson pairs), so its cost per case overstates the default grid's.
This solves whole default-grid geometries instead: for each sampled gap and bond radius, one
:func:`bondcontact.studies.atlas.solve_job` with every modulus, Poisson pair and load of the default grid, and
records the CPU-s of each geometry (all its 81 cases and five loads). The estimate: per gap, the mean over the
sampled radii, interpolated in log(gap) to the grid's seven gaps, times its 17 radii; the spread of the sampled
geometries is printed beside it.

    .venv/bin/python benchmarks/bench_atlas_default.py --radius-ratio 2            # 9 geometries, ~10 min
    .venv/bin/python benchmarks/bench_atlas_default.py --radius-ratio 2 --bond-radius-ratios 0.045,0.45,0.98
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path

# One BLAS thread, as in an atlas batch (Snakemake sets these variables to a job's threads, 1 here): a
# multithreaded BLAS counts its threads' waiting as CPU time (a Lc/Ri 0.001 geometry read 72-115 CPU-s so).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "GOTO_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np
import yaml

from bondcontact.fem import axisymmetric as ax
from bondcontact.studies.atlas import Job, grid_from_config, solve_job

REPO = Path(__file__).resolve().parents[1]
GOAL_CPU_S = 3600.0  # 30 minutes on 2 cores


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radius-ratio", type=float, default=2.0)
    ap.add_argument("--bond-radius-ratios", default="0.045,0.27,0.92")
    ap.add_argument("--gap-ratios", default="0.001,0.0173,0.3")
    args = ap.parse_args(argv)
    default = grid_from_config(yaml.safe_load((REPO / "config" / "config.yaml").read_text())["atlas"])
    lams = [float(x) for x in args.bond_radius_ratios.split(",")]
    gaps = [float(x) for x in args.gap_ratios.split(",")]
    warm = replace(default, bond_radius_ratios=(0.5,), modulus_ratios=(1.0,), poisson_pairs=((0.25, 0.25),),
                   loads=("normal",))
    solve_job(Job(0.07, ((0.25, 0.25),), 1.0), warm)  # imports and gmsh's start-up outside the clocks
    cases = len(default.modulus_ratios) * len(default.poisson_pairs)
    print(f"Rj/Ri {args.radius_ratio:g}: each geometry {cases} cases x loads {', '.join(default.computed_loads)}")
    per_gap = {}
    for gap in gaps:
        for lam in lams:
            ax.LEVELS.clear()
            grid = replace(default, bond_radius_ratios=(lam,), gap_ratios=(gap,))
            t = time.process_time()
            ds = solve_job(Job(gap, default.poisson_pairs, args.radius_ratio), grid)
            cpu = time.process_time() - t
            nan = sum(int(ds[v].isnull().sum()) for v in ("kn", "kt", "kb", "ks") if v in ds)
            per_gap.setdefault(gap, []).append(cpu)
            print(f"  Lc/Ri {gap:g} Rb/Ri {lam:g}: {cpu:7.1f} CPU-s ({nan} NaN)", flush=True)
    g = np.array(sorted(per_gap))
    mean = np.array([np.mean(per_gap[x]) for x in g])
    lo = np.array([np.min(per_gap[x]) for x in g])
    hi = np.array([np.max(per_gap[x]) for x in g])
    n_lam = len(default.bond_radius_ratios)

    def total(values):
        return float(sum(n_lam * np.interp(np.log(x), np.log(g), values) for x in default.gap_ratios))

    est = total(mean)
    print(f"\nestimate for the default grid at Rj/Ri {args.radius_ratio:g} ({n_lam} x {len(default.gap_ratios)} "
          f"geometries, {n_lam * len(default.gap_ratios) * cases} cases per load): {est:,.0f} CPU-s "
          f"(sampled geometries' min / max give {total(lo):,.0f} / {total(hi):,.0f}); the whole grid's goal "
          f"<= {GOAL_CPU_S:,.0f} CPU-s")


if __name__ == "__main__":
    main()
