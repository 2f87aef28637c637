"""An atlas job's CPU time per case and load, before and after the mode-1 sweep savings, in one process.

The batches call :func:`bondcontact.fem.loads.fe_stiffness_moduli` once per geometry and load: each mesh
level is meshed and assembled once and solved for every modulus still refining (each modulus keeps its own
acceptance).  "Before" is that sweep as it was: every modulus refactorised on every level, and the bending
and shear sweeps completing each modulus's lateral matrix (one more factorisation of the other mode-1 class
on its finest level), which no consumer of a sweep reads (the coupling is the shear class's own moment).
"After": no lateral solve in a sweep, and on levels of >= PCG_MIN_DOFS unknowns a modulus within a spectral
spread PCG_MAX_SPREAD of the last factorised one is solved by CG preconditioned with those factors
(:meth:`bondcontact.fem.linalg.Constrained.solve_many`).  Prints, per load, CPU-s per case of both on the
same job, and the largest differences of value (relative, and over the estimate) and of the estimate
(round-off: the acceptance rule is not changed).  The default moduli are the default atlas grid's
(config/config.yaml, a factor 3.16 apart; at a factor 10 no modulus is within the spread and only the
lateral solve is saved).  ``--per-case`` adds the path before the shared ladders (fe_stiffness case by case).

    .venv/bin/python benchmarks/bench_atlas_batch.py [--bond-radius-ratios 0.045,0.27,0.82]
        [--modulus-ratios 0.01,0.0316,...,100] [--gap-ratio 0.0173] [--loads normal,torsion,bending,shear,coupling]
        [--per-case]
"""

import argparse
import math
import time
from dataclasses import replace

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import fourier_moduli, linalg
from bondcontact.fem import loads as L
from bondcontact.fem.result import ConvergenceError
from bondcontact.studies.atlas import SCALE

ATLAS_MODULI = "0.01,0.0316,0.1,0.316,1,3.16,10,31.6,100"


def case(bond_radius_ratio: float, modulus_ratio: float, gap_ratio: float) -> BondedPair:
    """An atlas case (equal pair, nu = 0.25, the atlas's dimensional scale)."""
    return BondedPair(bond_radius_ratio=bond_radius_ratio, modulus_ratio=modulus_ratio, gap_ratio=gap_ratio,
                      poisson=0.25, poisson_bond=0.25, **SCALE)


def floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def before(c: BondedPair, load: str, moduli: list[float], rtol: float, shear: dict) -> list:
    """The sweep before: refactorised per modulus, the lateral matrix completed (normalised as loads._fe);
    the coupling read from the shear sweep of the same geometry, kept in ``shear`` (as the batches did)."""
    if load == "normal":
        return L.fe_stiffness_moduli(c, load, moduli, rtol)  # unchanged (no CG, no lateral matrix)
    if load == "coupling" and c.bond_radius_ratio in shear:
        results = shear[c.bond_radius_ratio]
    else:
        spread = linalg.PCG_MAX_SPREAD
        linalg.PCG_MAX_SPREAD = 0.0
        try:
            results = fourier_moduli.solve_moduli(c, "shear" if load == "coupling" else load, moduli, rtol=rtol,
                                           loaded_section="free", errors="return", lateral=True)
        finally:
            linalg.PCG_MAX_SPREAD = spread
        if load == "shear":
            shear[c.bond_radius_ratio] = results
    out = []
    for m, r in zip(moduli, results):
        cm = replace(c, modulus_ratio=m)
        if isinstance(r, ConvergenceError):
            out.append(r)
        elif load == "coupling":
            out.append((r.lateral_stiffness_matrix["coupling"] / (cm.Ep * cm.Rp**2), math.nan))
        else:
            out.append((r.stiffness_normalised, r.estimated_rel_error))
    return out


def pairs(results) -> list[tuple[float, float]]:
    return [(math.nan, r.result.estimated_rel_error) if isinstance(r, ConvergenceError) else r for r in results]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bond-radius-ratios", type=floats, default=floats("0.045,0.27,0.82"))
    ap.add_argument("--modulus-ratios", type=floats, default=floats(ATLAS_MODULI))
    ap.add_argument("--gap-ratio", type=float, default=0.0173)
    ap.add_argument("--loads", default="normal,torsion,bending,shear,coupling")
    ap.add_argument("--rtol", type=float, default=1e-3)
    ap.add_argument("--per-case", action="store_true", help="also time fe_stiffness case by case")
    args = ap.parse_args()
    g, lam, mr = args.gap_ratio, args.bond_radius_ratios, args.modulus_ratios
    n = len(lam) * len(mr)
    L.fe_stiffness_moduli(case(0.5, 1.0, g), "bending", [1.0], args.rtol)  # gmsh's and the imports' start-up
    totals = {"before": 0.0, "after": 0.0}
    loads = args.loads.split(",")
    # geometry by geometry, each load's sweep timed alone: the coupling right after the shear of its geometry
    # reads that sweep's results (in a batch it costs nothing), before and after alike
    values = {(name, load): {} for name in ("before", "after") for load in loads}
    cpu = {(name, load): 0.0 for name in ("before", "after") for load in loads}
    shear: dict = {}
    for x in lam:
        for name in ("before", "after"):
            ax.LEVELS.clear()
            for load in loads:
                t = time.process_time()
                c = case(x, mr[0], g)
                results = before(c, load, mr, args.rtol, shear) if name == "before" else \
                    L.fe_stiffness_moduli(c, load, mr, args.rtol)
                cpu[(name, load)] += time.process_time() - t
                values[(name, load)].update({(x, m): v for m, v in zip(mr, pairs(results))})
    for load in loads:
        runs = {name: (values[(name, load)], cpu[(name, load)]) for name in ("before", "after")}
        if args.per_case:
            ax.LEVELS.clear()
            t = time.process_time()
            for x in lam:
                for m in mr:
                    try:
                        L.fe_stiffness(case(x, m, g), load, args.rtol)
                    except ConvergenceError:
                        pass
            per_case = f"case by case {(time.process_time() - t) / n:.3f}, "
        else:
            per_case = ""
        (old, t_old), (new, t_new) = runs["before"], runs["after"]
        totals["before"] += t_old
        totals["after"] += t_new
        finite = [k for k in old if math.isfinite(old[k][0])]
        worst = max([abs(new[k][0] / old[k][0] - 1) for k in finite], default=0.0)
        over = max([abs(new[k][0] / old[k][0] - 1) / old[k][1] for k in finite if old[k][1] > 0], default=0.0)
        d_est = max([abs(new[k][1] - old[k][1]) for k in old if math.isfinite(old[k][1])], default=0.0)
        same_nan = all(math.isfinite(old[k][0]) == math.isfinite(new[k][0]) for k in old)
        print(f"{load}: {n} cases; CPU-s/case {per_case}shared before {t_old / n:.3f}, after {t_new / n:.3f} "
              f"(x{t_old / max(t_new, 1e-9):.2f}); max |after/before - 1| = {worst:.1e} ({over:.1e} of the "
              f"estimate), max |d estimate| = {d_est:.1e}, same unconverged cases: {same_nan}", flush=True)
    print(f"all loads: CPU-s/case before {totals['before'] / n:.3f}, after {totals['after'] / n:.3f} "
          f"(x{totals['before'] / max(totals['after'], 1e-9):.2f})")


if __name__ == "__main__":
    main()
