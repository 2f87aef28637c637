"""The two sparse Cholesky factorisations of :class:`bondcontact.fem.linalg.Constrained`, CHOLMOD (through cvxopt)
and QDLDL, on the models' own matrices and on atlas sweeps, in one process.

1. **Levels**: the free block of a normal and a bending level (Rb/Rp 0.27, Lc/Rp 0.0173, Ep/Eb 1) at the given mesh scales:
   CPU seconds of the first factorisation (ordering, symbolic and numeric), of a refactorisation (numbers only,
   the pattern's symbolic part reused, as every further modulus on a level does) and of one solve; medians of
   ``--repeat`` runs, the two factorisations interleaved.
2. **Sweeps**: every load's sweep over the default atlas's nine Ep/Eb (:func:`bondcontact.fem.loads.fe_stiffness_moduli`)
   on the given geometries, once with each factorisation, geometry by geometry: CPU-s per case and load, and the
   largest difference of the values (relative, and over their estimated error) and of the estimates.  The two
   factorisations are both direct and differ by round-off, so the levels a ladder takes, and hence its estimate,
   must be the same.

    .venv/bin/python benchmarks/bench_factorisation.py [--mesh-scales 2,1,0.5,0.25,0.125] [--loads normal,bending] [--repeat 3]
        [--bond-radius-ratios 0.045,0.27,0.82] [--gap-ratio 0.0173] [--skip-sweeps]
"""

import argparse
import math
import statistics
import time

import numpy as np
import scipy.sparse as sp

from bondcontact.case import BondedPair
from bondcontact.fem import axisymmetric as ax
from bondcontact.fem import fourier_moduli, linalg
from bondcontact.fem import loads as L
from bondcontact.fem.mesh2d import MeshSizes
from bondcontact.fem.result import ConvergenceError
from bondcontact.studies.atlas import SCALE

MODULI = (0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0)
LOADS = ("normal", "torsion", "bending", "shear", "coupling")


def floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def case(bond_radius_ratio: float, modulus_ratio: float, gap_ratio: float) -> BondedPair:
    return BondedPair(bond_radius_ratio=bond_radius_ratio, modulus_ratio=modulus_ratio, gap_ratio=gap_ratio,
                      poisson=0.25, poisson_bond=0.25, **SCALE)


def free_block(load: str, mesh_scale: float):
    """``(solver, data)``: a fresh :class:`~bondcontact.fem.linalg.Constrained` of ``load``'s level at Rb/Rp 0.27,
    Lc/Rp 0.0173, Ep/Eb 1, and the stiffness's data (public API: the mesher, the assembly, the constraints)."""
    from bondcontact.fem import fourier
    from bondcontact.fem.mesh2d import mesh_half_model

    c = case(0.27, 1.0, 0.0173)
    am = mesh_half_model(c, mesh_scale, 2, MeshSizes(), grade_loaded_edge=False)
    poissons = {"sphere": c.poisson, "bond": c.poisson_bond}
    if load == "normal":
        stiffness = ax.assemble(am.mesh, poissons, 2)
        prescribed = ax.dirichlet(stiffness.basis, "free")[0]
    else:
        stiffness = fourier_moduli.assemble_parts(am.mesh, poissons, load, 2)
        prescribed = fourier.constraints(stiffness.basis, load, "free").D
    return (lambda: linalg.Constrained(stiffness.pattern, prescribed)), stiffness.data({"sphere": c.Ep, "bond": c.Eb})


def time_level(load: str, mesh_scale: float, repeat: int) -> None:
    make, data = free_block(load, mesh_scale)
    size = make().size
    b = np.random.default_rng(0).random(size)
    times = {name: {"first": [], "again": [], "solve": []} for name in ("qdldl", "cholmod")}
    answers = {}
    for _ in range(repeat):
        for name in ("qdldl", "cholmod"):
            s = make()
            s.factorisation = name
            t = time.process_time()
            s.factorise(data)
            times[name]["first"].append(time.process_time() - t)
            t = time.process_time()
            s.factorise(data)
            times[name]["again"].append(time.process_time() - t)
            t = time.process_time()
            answers[name] = s.backsolve(b)
            times[name]["solve"].append(time.process_time() - t)
    A = sp.csc_matrix((data[s.keep], s.indices, s.indptr), shape=(size, size))
    A = A + sp.triu(A, 1).T
    residual = {name: np.linalg.norm(A @ x - b) / np.linalg.norm(b) for name, x in answers.items()}
    med = {name: {k: statistics.median(v) for k, v in t.items()} for name, t in times.items()}
    q, c_ = med["qdldl"], med["cholmod"]
    print(f"{load} level, mesh scale {mesh_scale:g}: {size} unknowns, {A.nnz} nonzeros ({s.keep.size} in the upper "
          f"triangle, linalg.CHOLMOD_MIN_NONZEROS's count); CPU-ms, median of {repeat}: "
          f"first factorisation qdldl {1e3 * q['first']:.3f} cholmod {1e3 * c_['first']:.3f} (x{q['first'] / c_['first']:.1f}); "
          f"refactorisation qdldl {1e3 * q['again']:.3f} cholmod {1e3 * c_['again']:.3f} (x{q['again'] / c_['again']:.1f}); "
          f"solve qdldl {1e3 * q['solve']:.3f} cholmod {1e3 * c_['solve']:.3f} (x{q['solve'] / c_['solve']:.1f}); "
          f"residual of a random right-hand side qdldl {residual['qdldl']:.0e}, cholmod {residual['cholmod']:.0e}",
          flush=True)


def pairs(results) -> list[tuple[float, float]]:
    return [(math.nan, r.result.estimated_rel_error) if isinstance(r, ConvergenceError) else r for r in results]


def sweeps(lam: list[float], gap: float) -> None:
    n = len(lam) * len(MODULI)
    cpu = {(name, load): 0.0 for name in ("qdldl", "cholmod") for load in LOADS}
    values = {(name, load): {} for name in ("qdldl", "cholmod") for load in LOADS}
    saved = linalg.FACTORISATION
    try:
        for x in lam:
            for name in ("qdldl", "cholmod"):
                linalg.FACTORISATION = name
                ax.LEVELS.clear()
                for load in LOADS:  # the coupling after the shear, as in an atlas job
                    t = time.process_time()
                    results = L.fe_stiffness_moduli(case(x, MODULI[0], gap), load, list(MODULI), 1e-3)
                    cpu[(name, load)] += time.process_time() - t
                    values[(name, load)].update({(x, m): v for m, v in zip(MODULI, pairs(results))})
    finally:
        linalg.FACTORISATION = saved
        ax.LEVELS.clear()
    total = {"qdldl": 0.0, "cholmod": 0.0}
    print(f"\nsweeps: Rb/Rp {', '.join(f'{x:g}' for x in lam)}, Lc/Rp {gap:g}, nine Ep/Eb, rtol 1e-3 ({n} cases "
          "per load); CPU-s per case", flush=True)
    for load in LOADS:
        old, new = values[("qdldl", load)], values[("cholmod", load)]
        total["qdldl"] += cpu[("qdldl", load)]
        total["cholmod"] += cpu[("cholmod", load)]
        finite = [k for k in old if math.isfinite(old[k][0]) and math.isfinite(new[k][0])]
        rel = max([abs(new[k][0] / old[k][0] - 1) for k in finite], default=0.0)
        over = max([abs(new[k][0] / old[k][0] - 1) / old[k][1] for k in finite if old[k][1] > 0], default=0.0)
        d_est = max([abs(new[k][1] / old[k][1] - 1) for k in finite if old[k][1] > 0], default=0.0)
        same = all(math.isfinite(old[k][0]) == math.isfinite(new[k][0]) for k in old)
        print(f"  {load:8s} qdldl {cpu[('qdldl', load)] / n:.3f}  cholmod {cpu[('cholmod', load)] / n:.3f}  "
              f"(x{cpu[('qdldl', load)] / max(cpu[('cholmod', load)], 1e-9):.2f}); max |cholmod/qdldl - 1| = "
              f"{rel:.1e} ({over:.1e} of the estimate), estimates' max relative change {d_est:.1e}, same "
              f"unconverged cases: {same}", flush=True)
    print(f"  all loads: qdldl {total['qdldl'] / n:.3f}, cholmod {total['cholmod'] / n:.3f} CPU-s per case "
          f"(x{total['qdldl'] / total['cholmod']:.2f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh-scales", type=floats, default=floats("2,1,0.5,0.25,0.125"))
    ap.add_argument("--loads", default="normal,bending", help="the levels' loads (normal, torsion, bending, shear)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--bond-radius-ratios", type=floats, default=floats("0.045,0.27,0.82"))
    ap.add_argument("--gap-ratio", type=float, default=0.0173)
    ap.add_argument("--skip-sweeps", action="store_true")
    args = ap.parse_args()
    import importlib.util

    if importlib.util.find_spec("cvxopt") is None:
        raise SystemExit("bench_factorisation: needs cvxopt (pip install '.[fast]')")
    with linalg.single_threaded_blas():
        L.fe_stiffness_moduli(case(0.5, 1.0, 0.0173), "bending", [1.0], 1e-3)  # imports and gmsh's start-up
        for load in args.loads.split(","):
            for s in args.mesh_scales:
                time_level(load, s, args.repeat)
        if not args.skip_sweeps:
            sweeps(args.bond_radius_ratios, args.gap_ratio)


if __name__ == "__main__":
    main()
