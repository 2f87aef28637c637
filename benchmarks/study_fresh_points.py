"""The packaged atlas evaluators' error on fresh FE points: drawn like the check points, with a seed used for nothing else.

The rule ``atlas_fit`` measures each evaluator on its atlas's check points (``atlas/check_points`` points,
``check_seed``: 100 points for each packaged atlas, seed 14).  That sample is small, and a choice made after seeing
it (as the normal load's break at Ep = Eb was: docs/atlas.md) is measured again here on points it did not see.
This draws ``--n`` points with ``--seed`` by the same rule (:func:`bondcontact.studies.atlas.check_points`:
off every grid line, one in four with an independent nu_b), solves them by FE at the atlas's rtol, and prints
each load's largest and median relative error of the packaged evaluator (the default ``--method atlas``)
beside issue 14's goal, and where the largest sits.  ``--kinked`` measures the evaluator with its spline broken
at Ep = Eb for other loads than :data:`bondcontact.surrogate.evaluator.KINKED_AT_EQUAL_MODULI`.

    .venv/bin/python benchmarks/study_fresh_points.py                          # lateral atlas, 40 points: ~1 min
    .venv/bin/python benchmarks/study_fresh_points.py --points p.nc            # reuse (or first save) the FE points
    .venv/bin/python benchmarks/study_fresh_points.py --kinked normal,torsion,bending --points p.nc

Measured 2026-12-18, max / median %, the evaluators packaged since 75e63de (20 Rb/Rp, torsion and bending
broken at Ep = Eb): seed 16 (40 points) torsion 0.12 / 0.027, bending 0.53 / 0.045, shear 0.64 / 0.022; seed 20
(60) normal 0.22 / 0.027, torsion 0.19 / 0.027, bending 0.59 / 0.034, shear 0.68 / 0.022; ``--bond-radius-range
0.98,1``, seeds 18 / 19 (30 each): normal 0.22 / 0.25, torsion 0.16 / 1.49, bending 0.12 / 1.47, shear 0.16 /
0.30.  The atlases packaged before (17 Rb/Rp) had reached 3.3 / 13 / 6.4 / 15 % on the last two (docs/atlas.md,
"The last cell of Rb/Rp").  Seeds 16 and 18 were drawn log-uniform in Rb/Rp, before ``check_points`` drew in the
evaluator's coordinate: run again, they draw other points (seeds 19 and 20 were drawn as now).
"""

from __future__ import annotations

import argparse
import os
import sys
from importlib.resources import files
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "GOTO_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one BLAS thread, as in an atlas batch

import xarray as xr
import yaml

from bondcontact.studies.atlas import check_points, grid_from_config, solve_points
from bondcontact.studies.atlas_fit import evaluator_errors
from bondcontact.surrogate import evaluator

REPO = Path(__file__).resolve().parents[1]
#: the atlas config overlay -> the packaged atlas it built
PACKAGED = {"config/atlas-lateral.yaml": "stiffness_atlas_lateral.nc", "config/atlas-normal.yaml": "stiffness_atlas.nc"}
GOAL = 0.005  # issue 14: the evaluator within 0.5 % inside the domain


def atlas_config(overlay: str) -> dict:
    base = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["atlas"]
    return {**base, **yaml.safe_load((REPO / overlay).read_text())["atlas"]}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/atlas-lateral.yaml", choices=sorted(PACKAGED))
    ap.add_argument("--seed", type=int, default=16, help="not the atlas config's check_seed")
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--points", default=None, help="netCDF of the FE points: read if it exists, else written")
    ap.add_argument("--kinked", default=None, help="loads whose spline breaks at Ep = Eb (default: the evaluator's)")
    ap.add_argument("--bond-radius-range", default=None, metavar="LO,HI",
                    help="draw Rb/Rp log-uniformly in (LO, HI) only (default: the atlas's whole range)")
    ap.add_argument("--atlas", default=None, help="measure this atlas dataset instead of the packaged one")
    args = ap.parse_args(argv)
    config = atlas_config(args.config)
    if args.seed == config["check_seed"]:
        ap.error(f"--seed {args.seed} is the atlas's own check_seed: those points are the check points")
    if args.kinked is not None:
        evaluator.KINKED_AT_EQUAL_MODULI = tuple(filter(None, args.kinked.split(",")))
    grid = grid_from_config(config)
    sampled = grid
    if args.bond_radius_range:
        lo, hi = (float(x) for x in args.bond_radius_range.split(","))
        if not grid.bond_radius_ratios[0] <= lo < hi <= grid.bond_radius_ratios[-1]:
            ap.error(f"--bond-radius-range must lie in the atlas's [{grid.bond_radius_ratios[0]}, "
                     f"{grid.bond_radius_ratios[-1]}]")
        sampled = grid_from_config({**config, "bond_radius_ratios": [lo, hi]})
    if args.points and Path(args.points).exists():
        with xr.open_dataset(args.points) as ds:
            points = ds.load()
        if (points.sizes["point"] != args.n or int(points.attrs.get("seed", -1)) != args.seed
                or points.attrs.get("bond_radius_range") != (args.bond_radius_range or "the atlas's")):
            sys.exit(f"{args.points} holds {points.sizes['point']} points of seed {points.attrs.get('seed')}, "
                     f"(Rb/Rp range {points.attrs.get('bond_radius_range')}), not {args.n} of seed {args.seed}")
    else:
        points = solve_points(check_points(sampled, args.n, args.seed), grid, log=sys.stderr)
        points.attrs["seed"] = args.seed
        points.attrs["bond_radius_range"] = args.bond_radius_range or "the atlas's"
        if args.points:
            points.to_netcdf(args.points)
    path = args.atlas or str(files("bondcontact.surrogate") / "data" / PACKAGED[args.config])
    with xr.open_dataset(path) as ds:
        atlas = ds.load()
    print(f"{args.config}: {args.n} fresh FE points (seed {args.seed}, Rb/Rp {args.bond_radius_range or 'anywhere'}), "
          f"the evaluators of {'the packaged atlas' if args.atlas is None else args.atlas} "
          f"(breaks at Ep = Eb: {', '.join(evaluator.KINKED_AT_EQUAL_MODULI) or 'none'})")
    print(f"{'load':9s} {'max %':>7s} {'goal %':>7s} {'median %':>9s} {'refused':>7s}  worst at")
    for load in [name for name in config["loads"] if name in evaluator.SYMBOL]:
        e = evaluator_errors(path, points, atlas, None, load)["check_points"]
        worst = ", ".join(f"{k} {v:g}" for k, v in e["worst_at"].items())
        print(f"{load:9s} {100 * e['max_abs_rel_error']:7.3f} {100 * GOAL:7.1f} {100 * e['median_abs_rel_error']:9.4f} "
              f"{e['refused']:7d}  {worst}")


if __name__ == "__main__":
    main()
