"""The full pair's meshes with gmsh's default curve integration (1e-9) and the half model's 1e-5, in one process.

Until f150375 the full-pair mesher (:func:`bondcontact.fem.mesh2d_pair.mesh_pair_model`) left gmsh's
``Mesh.LcIntegrationPrecision`` at its default, 1e-9, where the half model had used 1e-5 since d5ed62c
(:data:`bondcontact.fem.mesh2d.LC_INTEGRATION_PRECISION`: 20,000-37,000 evaluations of the size law per mesh
against about 2,000).  This alternates the two settings (``mesh2d.LC_INTEGRATION_PRECISION``, which both 2D
meshers read through :func:`bondcontact.fem.mesh2d.set_meshing_options`; only full pairs are meshed here), with every
cache of assembled levels emptied before each run, and prints per geometry:

- ``mesh``: CPU-s of one ``mesh_pair_model`` at each of ``--scales`` (median of ``--repeat``), and node counts;
- ``solve``: CPU-s of each load's ``solve_case`` at ``--rtol`` (median of ``--repeat``), and
  ``ratio = |v_new/v_old - 1| / (est_old + est_new)``: the two meshes' answers agree within their estimates
  when ratio <= 1;
- with ``--job``, instead: one whole default-grid geometry (an atlas job's 81 cases, nine Ep/Eb x nine Poisson
  pairs, every load: :func:`bondcontact.studies.atlas.solve_job`), each setting ``--repeat`` times alternated,
  and the same ratio over its 81 x 4 values.

    .venv/bin/python benchmarks/bench_pair_mesh.py                       # Rj/Ri 2 and 4, 3 geometries, ~3 min
    .venv/bin/python benchmarks/bench_pair_mesh.py --radius-ratios 2 --bond-radius-ratios 0.6 --repeat 5
    .venv/bin/python benchmarks/bench_pair_mesh.py --job --radius-ratios 2 --bond-radius-ratios 0.27 \
        --gap-ratio 0.0173 --repeat 2                                     # ~6 min
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import replace
from pathlib import Path

# One BLAS thread, as in an atlas batch (Snakemake sets these variables to a job's threads, 1 here): a
# multithreaded BLAS counts its threads' waiting as CPU time (a Lc/Ri 0.001 geometry read 72-115 CPU-s so).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "GOTO_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import loads as L
from bondcontact.fem import mesh2d, mesh2d_pair
from bondcontact.fem.result import ConvergenceError

REPO = Path(__file__).resolve().parents[1]
SETTINGS = {"before (1e-9)": 1e-9, "after (1e-5)": 1e-5}
LOADS = ("normal", "torsion", "bending", "shear")


def floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def clear() -> None:
    ax.LEVELS.clear()
    L.clear_caches()


def cpu(fn, repeat: int):
    """(median CPU-s, last result) of ``repeat`` calls, the caches emptied before each."""
    times, out = [], None
    for _ in range(repeat):
        clear()
        t = time.process_time()
        out = fn()
        times.append(time.process_time() - t)
    return statistics.median(times), out


def solve(case: BondedPair, load: str, rtol: float) -> tuple[float, float]:
    try:
        return L.fe_stiffness(case, load, rtol)
    except ConvergenceError as exc:
        return float("nan"), exc.result.estimated_rel_error


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radius-ratios", default="2,4")
    ap.add_argument("--bond-radius-ratios", default="0.1,0.6,1.0")
    ap.add_argument("--gap-ratio", type=float, default=0.07)
    ap.add_argument("--modulus-ratio", type=float, default=2.0)
    ap.add_argument("--scales", default="1,0.5,0.25")
    ap.add_argument("--rtol", type=float, default=1e-3)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--job", action="store_true", help="one default-grid geometry per setting (see above)")
    args = ap.parse_args(argv)
    if args.job:
        return job(args)
    solve(BondedPair(0.5, 1.0, partner_radius_ratio=2.0), "normal", 1e-2)  # imports, gmsh start-up
    totals = {name: {"mesh": 0.0, "solve": 0.0} for name in SETTINGS}
    worst = 0.0
    for rho in floats(args.radius_ratios):
        for lam in floats(args.bond_radius_ratios):
            case = BondedPair(lam, args.modulus_ratio, args.gap_ratio, partner_radius_ratio=rho)
            print(f"Rj/Ri {rho:g}, Rb/Ri {lam:g}, Lc/Ri {args.gap_ratio:g}, Ep/Eb {args.modulus_ratio:g}")
            for s in floats(args.scales):
                row = []
                for name, precision in SETTINGS.items():
                    mesh2d.LC_INTEGRATION_PRECISION = precision
                    t, am = cpu(lambda: mesh2d_pair.mesh_pair_model(case, s), args.repeat)  # noqa: B023
                    totals[name]["mesh"] += t
                    row.append(f"{name} {t:.3f} s {am.counts['nodes']} nodes")
                print(f"  mesh  scale {s:<5g} " + "; ".join(row), flush=True)
            for load in LOADS:
                got = {}
                for name, precision in SETTINGS.items():
                    mesh2d.LC_INTEGRATION_PRECISION = precision
                    got[name] = cpu(lambda: solve(case, load, args.rtol), args.repeat)  # noqa: B023
                    totals[name]["solve"] += got[name][0]
                (t0, (v0, e0)), (t1, (v1, e1)) = got.values()
                ratio = abs(v1 / v0 - 1.0) / (e0 + e1)
                worst = max(worst, ratio)
                print(f"  solve {load:<8} {t0:.3f} -> {t1:.3f} CPU-s (x{t0 / t1:.2f}); {v0:.7g} (est {e0:.2g}) -> "
                      f"{v1:.7g} (est {e1:.2g}), ratio {ratio:.2f}", flush=True)
    mesh2d.LC_INTEGRATION_PRECISION = SETTINGS["after (1e-5)"]
    (b, a) = totals.values()
    print(f"\nall geometries: meshing {b['mesh']:.2f} -> {a['mesh']:.2f} CPU-s (x{b['mesh'] / a['mesh']:.2f}); "
          f"single solves at rtol {args.rtol:g} {b['solve']:.2f} -> {a['solve']:.2f} CPU-s "
          f"(x{b['solve'] / a['solve']:.2f}); largest |difference| / summed estimates {worst:.2f} (agree: <= 1)")


def job(args) -> None:
    import numpy as np
    import yaml

    from bondcontact.studies.atlas import Job, grid_from_config, solve_job

    default = grid_from_config(yaml.safe_load(REPO.joinpath("config", "config.yaml").read_text())["atlas"])
    rho, lam = floats(args.radius_ratios)[0], floats(args.bond_radius_ratios)[0]
    grid = replace(default, bond_radius_ratios=(lam,), gap_ratios=(args.gap_ratio,))
    run = Job(args.gap_ratio, default.poisson_pairs, rho)
    solve_job(Job(0.07, ((0.25, 0.25),), 2.0), replace(grid, bond_radius_ratios=(0.5,), modulus_ratios=(1.0,),
                                                       poisson_pairs=((0.25, 0.25),), loads=("normal",)))
    times, last = {name: [] for name in SETTINGS}, {}
    for _ in range(args.repeat):
        for name, precision in SETTINGS.items():
            mesh2d.LC_INTEGRATION_PRECISION = precision
            clear()
            t = time.process_time()
            last[name] = solve_job(run, grid)
            times[name].append(time.process_time() - t)
            print(f"  {name}: {times[name][-1]:.1f} CPU-s", flush=True)
    mesh2d.LC_INTEGRATION_PRECISION = SETTINGS["after (1e-5)"]
    old, new = last.values()
    worst = 0.0
    for s in ("kn", "kt", "kb", "ks"):
        r = np.abs(new[s] / old[s] - 1.0) / (new[s + "_estimated_rel_error"] + old[s + "_estimated_rel_error"])
        worst = max(worst, float(r.max()))
    (b, a) = (statistics.median(v) for v in times.values())
    print(f"Rj/Ri {rho:g}, Rb/Ri {lam:g}, Lc/Ri {args.gap_ratio:g}, {default.computed_loads}: {b:.1f} -> {a:.1f} "
          f"CPU-s per geometry (x{b / a:.2f}, median of {args.repeat}); largest |difference| / summed estimates "
          f"{worst:.2f} (agree: <= 1)")


if __name__ == "__main__":
    main()
