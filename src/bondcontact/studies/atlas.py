"""The stiffness atlas: every load's FE stiffness over a grid of the bond's dimensionless parameters.

Axes (the config's ``atlas:`` section): ``bond_radius_ratio`` Rb/min(Ri, Rj), ``modulus_ratio`` Ep/Eb,
``gap_ratio`` Lc/Ri, ``poisson_pair`` (the particles' and the bond's Poisson ratios: equal pairs, plus a
few with nu_b != nu_p) and ``radius_ratio`` Rj/Ri.  Values are the loads' normalised stiffnesses
(:func:`bondcontact.loads.normalisation`), each with its estimated relative error and a converged flag.

What gets computed is what the models can do: the loads :func:`bondcontact.loads.available` lists and,
until the FE model takes unequal pairs, Rj/Ri = 1 only.  The rest of the grid asked for is named in the
dataset's attributes (``loads_not_computed``, ``radius_ratios_not_computed``) with the reason, and never
filled with an invented value.

A job (:func:`solve_job`) is one gap and size ratio: every bond radius of it, each solved for every modulus
ratio and Poisson pair at once, so a model that reuses a geometry's mesh, sparsity pattern and strain
operators across moduli and Poisson ratios pays for them once per geometry.  :func:`merge` joins the jobs
into the atlas.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from ..fem import loads as loads_
from ..case import BondedPair
from ..fem.result import ConvergenceError
from ..output.dataset import set_cf_attrs
from ..surrogate.coordinates import inverse_lam, transform
from .atlas_grid import AtlasGrid, Job, grid_from_config, job_key, jobs, unequal_pairs_supported

__all__ = ["Job", "AtlasGrid", "grid_from_config", "jobs", "job_key", "solve_job", "merge", "check_points",
           "solve_points", "unequal_pairs_supported", "AXES", "VARIABLE_ATTRS", "SCALE"]

#: the atlas's axes: name -> (long_name, units)
AXES: dict[str, tuple[str, str]] = {
    "radius_ratio": ("sphere radius ratio Rj/Ri", "1"),
    "bond_radius_ratio": ("bond radius over the smaller sphere's radius, Rb/min(Ri, Rj) (Eq. 4's lambda)", "1"),
    "modulus_ratio": ("particle over bond Young's modulus, Ep/Eb", "1"),
    "gap_ratio": ("gap between the sphere surfaces on the axis over the radius of sphere i, Lc/Ri", "1"),
    "poisson_pair": ("index of the (particle, bond) Poisson-ratio pair", "1"),
    "poisson": ("Poisson's ratio of the particles", "1"),
    "poisson_bond": ("Poisson's ratio of the bond", "1"),
}

#: the symbol of each load's stiffness in the dataset
SYMBOLS = {"normal": "kn", "torsion": "kt", "bending": "kb", "shear": "ks", "coupling": "ksb"}


def VARIABLE_ATTRS(load: str) -> dict[str, tuple[str, str]]:
    """CF attributes of one load's variables."""
    s = SYMBOLS[load]
    return {
        s: (f"{load} stiffness over {loads_.normalisation(load)}, finite elements", "1"),
        f"{s}_estimated_rel_error": (f"estimated relative error of {s} (Richardson, safety factor 3; NaN where "
                                     "the model gives no estimate of its own, as for the coupling)", "1"),
        f"{s}_converged": (f"1 if the FE ladder of {s} met rtol, 0 if it stopped first (then {s} is NaN), NaN if "
                           "the model cannot do this load for the case (the not_computed attribute says why)", "1"),
    }


#: the timing variable (one per load; named as provenance.VOLATILE_VARIABLES expects)
WALL_TIME_ATTRS = {"wall_time": ("wall time of each FE solve, all mesh levels, meshing included (in a batch: the "
                                 "geometry's, shared equally among its cases)", "s"),
                   "cpu_time": ("CPU time of each FE solve, as wall_time", "s"),
                   "load": ("load of the FE solve (normal, torsion, bending, shear, coupling)", None)}


#: the dimensional scale of every atlas case: the stiffness is linear in the moduli and the overlap, and its
#: normalised value does not depend on these (they are recorded in each dataset's provenance)
SCALE = {"particle_radius": 7.5e-3, "particle_modulus": 60e9, "overlap_ratio": 0.04}


def _case(job: Job, bond_radius_ratio: float, modulus_ratio: float, pair: tuple[float, float]) -> BondedPair:
    extra = {"partner_radius_ratio": job.radius_ratio} if job.radius_ratio != 1.0 else {}
    return BondedPair(bond_radius_ratio=bond_radius_ratio, modulus_ratio=modulus_ratio, gap_ratio=job.gap_ratio,
                      poisson=pair[0], poisson_bond=pair[1], **SCALE, **extra)


def _solve(case: BondedPair, load: str, rtol: float) -> tuple[float, float, float, float, str]:
    """(value, estimate, converged, wall time, message) of one FE stiffness.

    NaN with the message where the ladder did not converge (``converged`` 0) or the model cannot do the load
    for this case (``converged`` NaN: not attempted, e.g. the lateral loads of an unequal pair).
    """
    started = time.perf_counter()
    try:
        value, err = loads_.fe_stiffness(case, load, rtol)
        return value, err, 1.0, time.perf_counter() - started, ""
    except ConvergenceError as exc:
        return math.nan, exc.result.estimated_rel_error, 0.0, time.perf_counter() - started, str(exc)
    except loads_.LoadUnavailable as exc:
        return math.nan, math.nan, math.nan, 0.0, str(exc)


def _solve_cases(job: Job, bond_radius_ratio: float, modulus_ratios: Sequence[float], load: str, rtol: float):
    """Per Poisson pair and modulus ratio (pairs outer), (value, estimate, converged, message) of one geometry's
    FE stiffness, and the ``(wall, cpu)`` seconds of the whole geometry (its cases share the mesh levels:
    :func:`bondcontact.fem.loads.fe_stiffness_cases`)."""
    started = time.perf_counter(), time.process_time()
    cases = [_case(job, bond_radius_ratio, m, pair) for pair in job.poisson_pairs for m in modulus_ratios]
    try:
        results = loads_.fe_stiffness_cases(cases, load, rtol)
    except loads_.LoadUnavailable as exc:
        return [(math.nan, math.nan, math.nan, str(exc))] * len(cases), (0.0, 0.0)
    rows = []
    for result in results:
        if isinstance(result, ConvergenceError):
            rows.append((math.nan, result.result.estimated_rel_error, 0.0, str(result)))
        else:
            rows.append((result[0], result[1], 1.0, ""))
    return rows, (time.perf_counter() - started[0], time.process_time() - started[1])


def solve_job(job: Job, grid: AtlasGrid, log=None) -> xr.Dataset:
    """Solve one job: every bond radius (outer loop), every computed load, all Poisson pairs and moduli at once.

    The cases of a geometry and load share one refinement ladder whose levels are meshed and assembled
    once (:func:`bondcontact.fem.loads.fe_stiffness_cases`); each case's value is that of its own
    ladder.  ``wall_time`` and ``cpu_time`` are the geometry's, shared equally among its cases.
    """
    lam, mr, pairs = grid.bond_radius_ratios, grid.modulus_ratios, job.poisson_pairs
    shape = (1, len(lam), len(mr), 1, len(pairs))
    loads = grid.computed_loads
    out = {load: np.full((5,) + shape, np.nan) for load in loads}
    failures, refused = [], {}
    n = len(mr) * len(pairs)
    for i, x in enumerate(lam):
        for load in loads:  # the coupling right after the shear: it reads the shear sweep's lateral matrices
            rows, (wall, cpu) = _solve_cases(job, x, mr, load, grid.rtol)
            for k, (value, err, ok, why) in enumerate(rows):
                q, j = divmod(k, len(mr))
                out[load][:, 0, i, j, 0, q] = value, err, ok, wall / n, cpu / n
                if why and ok == 0.0:
                    failures.append(why)
                elif why:
                    refused.setdefault(load, why)
                if log is not None:
                    print(f"{load} Rb/Rp={x:g} Ep/Eb={mr[j]:g} nu={pairs[q][0]:g}/{pairs[q][1]:g} {job_key(job)}: "
                          f"{value:.6g} (est. {err:.2g}){' NOT CONVERGED' if why and ok == 0.0 else ''}", file=log,
                          flush=True)
            if log is not None:
                print(f"{load} Rb/Rp={x:g} {job_key(job)}: {len(mr)} moduli x {len(pairs)} Poisson pairs in "
                      f"{cpu:.2f} CPU-s ({wall:.2f} s wall)", file=log, flush=True)
    data = {}
    for load in loads:
        s = SYMBOLS[load]
        for k, suffix in enumerate(("", "_estimated_rel_error", "_converged")):
            data[s + suffix] = (tuple(AXES)[:5], out[load][k])
    data["wall_time"] = (("load",) + tuple(AXES)[:5], np.array([out[load][3] for load in loads]))
    data["cpu_time"] = (("load",) + tuple(AXES)[:5], np.array([out[load][4] for load in loads]))
    ds = xr.Dataset(
        data,
        coords={"load": list(loads), "radius_ratio": [job.radius_ratio],
                "bond_radius_ratio": list(lam), "modulus_ratio": list(mr),
                "gap_ratio": [job.gap_ratio], "poisson_pair": np.arange(len(pairs)),
                "poisson": ("poisson_pair", [p for p, _ in pairs]),
                "poisson_bond": ("poisson_pair", [b for _, b in pairs])},
        attrs={"title": f"FE stiffness of one atlas job ({job_key(job)})", "failures": "\n".join(failures),
               "not_computed": "\n".join(refused.values()), "job": job_key(job)},
    )
    return _with_cf_attrs(ds, grid.computed_loads)


def _with_cf_attrs(ds: xr.Dataset, loads: Sequence[str]) -> xr.Dataset:
    """The axes', every load's and the wall time's long_name and units (a batch file like the merged atlas)."""
    set_cf_attrs(ds, {k: v for k, v in AXES.items() if k in ds.variables})
    for load in loads:
        set_cf_attrs(ds, VARIABLE_ATTRS(load))
    set_cf_attrs(ds, WALL_TIME_ATTRS)
    return ds


def _pair_indices(grid: AtlasGrid, ds: xr.Dataset) -> list[int]:
    """The grid's index of each Poisson pair of a batch."""
    pairs = zip(ds.poisson.values.tolist(), ds.poisson_bond.values.tolist())
    return [grid.poisson_pairs.index((float(p), float(b))) for p, b in pairs]


def merge(batches: Sequence[xr.Dataset], grid: AtlasGrid) -> xr.Dataset:
    """Join the jobs into the atlas, with CF attributes and what was not computed (and why)."""
    parts = []
    for ds in batches:
        parts.append(ds.assign_coords(poisson_pair=_pair_indices(grid, ds)))
    atlas = xr.combine_by_coords([p.drop_vars(["poisson", "poisson_bond"]) for p in parts],
                                 combine_attrs="drop")
    pairs = np.array(grid.poisson_pairs)
    atlas = atlas.reindex(poisson_pair=np.arange(len(pairs)))
    atlas = atlas.assign_coords(poisson=("poisson_pair", pairs[:, 0]), poisson_bond=("poisson_pair", pairs[:, 1]))
    atlas = atlas.transpose(*list(AXES)[:5], ...)
    failures = [f for ds in batches for f in ds.attrs.get("failures", "").splitlines() if f]
    refused = [f for ds in batches for f in ds.attrs.get("not_computed", "").splitlines() if f]
    missing_loads = [load for load in grid.loads if load not in grid.computed_loads]
    missing_rr = [r for r in grid.radius_ratios if r not in grid.computed_radius_ratios]
    atlas.attrs = {
        "title": "Stiffness atlas of two elastic spheres joined by a cylindrical cement bond (finite elements)",
        "Conventions": "CF-1.10",
        "model": "axisymmetric finite elements (solve_case, model auto: the half model of an equal pair, the full pair "
                 "otherwise), P2, frictionless loaded sections (the spheres' equatorial "
                 "sections), refined until the estimated relative error is below rtol",
        "rtol": grid.rtol,
        "loads_computed": ", ".join(grid.computed_loads),
        "loads_not_computed": "; ".join(f"{load}: {loads_.reason_missing(load)}" for load in missing_loads),
        "radius_ratios_not_computed": (
            f"Rj/Ri = {', '.join(f'{r:g}' for r in missing_rr)}: not computed, the finite-element model "
            "solves equal pairs only (unequal pairs: issue 12)" if missing_rr else ""),
        "cases_solved": int(grid.cases),
        "cases_not_converged": len(failures),
        "failures": "\n".join(failures),
        "not_computed": "\n".join(refused),
        "comment": "Stiffness per unit relative motion of the two loaded sections (each moves by half of it), "
                   "normalised by Ei and powers of Ri (particle i). A NaN value is a ladder that did not meet rtol "
                   "within the dof budget; the failures attribute names each.",
    }
    return _with_cf_attrs(atlas, grid.computed_loads)


def check_points(grid: AtlasGrid, n: int, seed: int) -> list[dict]:
    """``n`` points drawn uniformly in the grid's transformed box: the evaluator's coordinates
    (:func:`bondcontact.surrogate.coordinates.transform`: ln Rb/Rp - (1 - Rb/Rp)^(1/4), the logs of the other
    ratios, Poisson ratios linear), so that each cell of the grid gets points in proportion to its width
    there.  (Drawn log-uniform in Rb/Rp, as until 2026-12-18, the last cell, 0.98-1, got 0.5 % of the points
    against its 8 % of the evaluator's Rb/Rp axis, and the evaluator's largest errors sat there unseen.)

    Off the grid by construction on every axis with more than one node (a point drawn on a grid line is
    redrawn), for measuring the evaluator and the
    closed form on FE values neither has seen.  Poisson ratios are equal pairs (nu_b = nu_p) drawn in the
    range of the equal pairs, except every fourth point, which takes an independent nu_b.

    A grid with several radius ratios Rj/Ri draws each point's ratio too (log-uniform, off its nodes) and adds
    the same point at Rj/Ri = 1 after it (if the grid holds 1): the pair measures the evaluator's factor k(Rj/Ri)/k(1) on its own,
    apart from the equal-pair atlas it multiplies (``2 n`` points).  A grid of one ratio draws no ratio, so
    its points are those of earlier runs.
    """
    rng = np.random.default_rng(seed)
    equal = [p for p, b in grid.poisson_pairs if p == b]
    lo_nu, hi_nu = min(equal), max(equal)
    bounds = {"bond_radius_ratio": grid.bond_radius_ratios, "modulus_ratio": grid.modulus_ratios,
              "gap_ratio": grid.gap_ratios}
    ratios = grid.computed_radius_ratios
    points: list[dict] = []
    drawn = 0
    xi_lam = [float(transform(x, 1.0, 1.0, 0.0)[0]) for x in (grid.bond_radius_ratios[0], grid.bond_radius_ratios[-1])]

    def draw(key, nodes):  # one uniform draw per axis, in the axes' order
        if key == "bond_radius_ratio" and len(nodes) > 1:
            return inverse_lam(rng.uniform(*xi_lam))
        return float(np.exp(rng.uniform(np.log(nodes[0]), np.log(nodes[-1]))))

    while drawn < n:
        p = {k: draw(k, v) for k, v in bounds.items()}
        p = {k: float(f"{x:.4g}") for k, x in p.items()}
        if any(x in bounds[k] for k, x in p.items() if len(bounds[k]) > 1):  # on a grid line: draw again
            continue
        nu = round(float(rng.uniform(lo_nu, hi_nu)), 3)
        nub = round(float(rng.uniform(lo_nu, hi_nu)), 3) if drawn % 4 == 3 else nu
        p.update(poisson=nu, poisson_bond=nub)
        if len(ratios) == 1:
            points.append({**p, "radius_ratio": ratios[0]})
        else:
            r = float(f"{np.exp(rng.uniform(np.log(ratios[0]), np.log(ratios[-1]))):.4g}")
            if r in ratios:
                continue
            points += [{**p, "radius_ratio": r}] + ([{**p, "radius_ratio": 1.0}] if 1.0 in ratios else [])
        drawn += 1
    return points


def solve_points(points: Sequence[Mapping], grid: AtlasGrid, log=None) -> xr.Dataset:
    """FE stiffness of every computed load at scattered ``points`` (a ``point`` dimension)."""
    cols = {k: np.array([p[k] for p in points], dtype=float) for k in
            ("bond_radius_ratio", "modulus_ratio", "gap_ratio", "poisson", "poisson_bond", "radius_ratio")}
    loads = grid.computed_loads
    out = {load: np.full((5, len(points)), np.nan) for load in loads}
    failures = []
    for i, p in enumerate(points):
        pair = (p["poisson"], p["poisson_bond"])
        job = Job(p["gap_ratio"], (pair,), p["radius_ratio"])
        for load in loads:  # the coupling right after the shear: it reads that solve's lateral matrix
            cpu = time.process_time()
            value, err, ok, wall, why = _solve(_case(job, p["bond_radius_ratio"], p["modulus_ratio"], pair), load,
                                               grid.rtol)
            out[load][:, i] = value, err, ok, wall, time.process_time() - cpu
            if why:
                failures.append(why)
            if log is not None:
                print(f"{load} point {i}: {p}: {value:.6g} (est. {err:.2g}, {wall:.2f} s)", file=log, flush=True)
    data = {}
    for load in loads:
        s = SYMBOLS[load]
        for k, suffix in enumerate(("", "_estimated_rel_error", "_converged")):
            data[s + suffix] = ("point", out[load][k])
    data["wall_time"] = (("load", "point"), np.array([out[load][3] for load in loads]))
    data["cpu_time"] = (("load", "point"), np.array([out[load][4] for load in loads]))
    ds = xr.Dataset(data, coords={"load": list(grid.computed_loads), "point": np.arange(len(points)),
                                  **{k: ("point", v) for k, v in cols.items()}})
    ds.attrs = {"title": "FE stiffness at points off the atlas grid (for measuring the evaluator and the closed form)",
                "Conventions": "CF-1.10", "rtol": grid.rtol, "failures": "\n".join(failures)}
    set_cf_attrs(ds, {k: v for k, v in AXES.items() if k in cols})
    set_cf_attrs(ds, {"point": ("index of the check point", "1")})
    for load in grid.computed_loads:
        set_cf_attrs(ds, VARIABLE_ATTRS(load))
    set_cf_attrs(ds, WALL_TIME_ATTRS)
    return ds

