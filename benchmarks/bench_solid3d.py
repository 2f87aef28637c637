"""Cost and force of the 3D model (bondcontact.fem.solid3d) over a ladder of mesh scales.

For each case, element order and mesh scale: dofs, the median over
``--repeats`` runs of the meshing / assembly / solve times, peak memory and the
force.  Every run is a fresh process, so the peak resident set size is that
run's own (Python and the libraries account for about 150 MB of it).

    .venv/bin/python benchmarks/bench_solid3d.py              # the two cases, both orders
    .venv/bin/python benchmarks/bench_solid3d.py --quick      # coarse ladder, one run each
    .venv/bin/python benchmarks/bench_solid3d.py --paper      # + the paper's own mesh recipe
    .venv/bin/python benchmarks/bench_solid3d.py --solvers    # assembly and solver against the old ones

``--solvers`` sets, in one process and alternately, the assembly (batched element matrices against
scikit-fem's ``linear_elasticity`` form, which it replaced) and the solve of the shear's two motions
(one Cholesky factorisation against AMG-preconditioned CG per motion, which it replaced below
``linalg.DIRECT_MAX_DOFS``) on the P2 levels of lambda = 0.6, Ep/Eb = 2: CPU seconds, medians of
``--repeats``, with the difference of the matrices and of the solutions.

Timings are wall-clock on whatever else the machine is running: the load
average is printed with them.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import resource
import statistics
import sys

from bondcontact.fem import solid3d
from bondcontact.case import BondedPair

CASES = {
    "lambda=0.6, Ep/Eb=2": BondedPair(bond_radius_ratio=0.6, modulus_ratio=2.0),
    "lambda=0.05, Ep/Eb=0.2 (hard)": BondedPair(bond_radius_ratio=0.05, modulus_ratio=0.2),
}
LADDER = {1: [1.0, 0.67, 0.44, 0.3], 2: [2.25, 1.5, 1.0, 0.67]}
QUICK_LADDER = {1: [1.0, 0.67], 2: [2.25, 1.5]}
#: The paper's mesh (section 4.1) is for Rb = 0.2 Rp; section 4.2 runs it at Ep/Eb = 0.2.
PAPER_CASE = BondedPair(bond_radius_ratio=0.2, modulus_ratio=0.2)
#: Address-space cap of each run, so that a run too big for the machine fails
#: with MemoryError instead of waking the OOM killer.
MEMORY_LIMIT_GB = 18


def _child(queue, case, scale, order, sizes):
    limit = MEMORY_LIMIT_GB * 2**30
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    try:
        out = solid3d.solve_level(case, mesh_scale=scale, element_order=order, sizes=sizes)
        queue.put(out)
    except MemoryError:
        queue.put({"error": f"MemoryError (over {MEMORY_LIMIT_GB} GB)"})
    except Exception as err:  # report and go on with the ladder
        queue.put({"error": f"{type(err).__name__}: {err}"})


def run_once(case, scale, order, sizes=solid3d.DEFAULT_SIZES) -> dict:
    """One level in a fresh process."""
    import queue as queues

    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_child, args=(queue, case, scale, order, sizes))
    proc.start()
    while True:
        try:
            out = queue.get(timeout=5.0)
            break
        except queues.Empty:
            if not proc.is_alive():  # killed (e.g. out of memory) before it could report
                out = {"error": f"the run died with exit code {proc.exitcode}"}
                break
    proc.join()
    return out


def measure(case, scale, order, repeats, sizes=solid3d.DEFAULT_SIZES) -> dict:
    runs = [run_once(case, scale, order, sizes) for _ in range(repeats)]
    bad = [r["error"] for r in runs if "error" in r]
    if bad:
        return {"error": bad[0]}
    med = {k: statistics.median(r["timings"][k] for r in runs) for k in ("mesh", "assemble", "solve")}
    forces = [r["force_N"] for r in runs]
    if max(forces) - min(forces) > 1e-9 * abs(forces[0]):  # threaded assembly sums in any order: 1e-15
        print(f"    warning: forces differ between repeats: {sorted(forces)}", file=sys.stderr)
    first = runs[0]
    return {
        "ndofs": first["ndofs"],
        "nelements": first["nelements"],
        "timings": med,
        "total": sum(med.values()),
        "peak_mb": max(r["peak_rss_mb"] for r in runs),
        "force_N": first["force_N"],
        "iterations": first["solver"]["iterations"],
    }


HEADER = f"{'order':>5} {'scale':>6} {'dofs':>9} {'tets':>8} {'mesh s':>7} {'asm s':>7} {'solve s':>8} {'total s':>8} {'peak MB':>8} {'its':>4} {'F/(Ep Rp^2)':>12}"


def row(order, scale, m, case) -> str:
    if "error" in m:
        return f"{order:>5} {scale:>6.3g}  {m['error']}"
    t = m["timings"]
    return (
        f"{order:>5} {scale:>6.3g} {m['ndofs']:>9d} {m['nelements']:>8d} {t['mesh']:>7.2f} {t['assemble']:>7.2f} "
        f"{t['solve']:>8.2f} {m['total']:>8.2f} {m['peak_mb']:>8.0f} {m['iterations']:>4d} "
        f"{m['force_N'] / (case.Ep * case.Rp**2):>12.7f}"
    )


def ladder(name, case, scales_by_order, repeats) -> dict:
    print(f"\n{name}: {case.label()}")
    print(HEADER)
    results = {}
    for order, scales in scales_by_order.items():
        done = []
        for scale in scales:
            m = measure(case, scale, order, repeats)
            print(row(order, scale, m, case), flush=True)
            if "error" not in m:
                done.append((scale, m["force_N"]))
        if len(done) >= 3:
            est = solid3d.richardson(*zip(*done), order_bounds=(0.5, 2.0 * order))
            print(
                f"      P{order} Richardson: F/(Ep Rp^2) = {est['extrapolated'] / (case.Ep * case.Rp**2):.7f}, "
                f"observed order {est['observed_order']:.2f}, finest level's estimated error {est['rel_error']:.1e}"
            )
        results[order] = done
    return results


def solvers(scales, repeats: int) -> None:
    """The assembly and the solver, each against the one it replaced, in this process (CPU seconds)."""
    import time

    import numpy as np
    from skfem import asm
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    from bondcontact.fem.linalg import single_threaded_blas, solve_constrained_many
    from bondcontact.fem.mesh3d import build_mesh

    case = CASES["lambda=0.6, Ep/Eb=2"]

    def cpu(f, *args):
        t = time.process_time()
        out = f(*args)
        return time.process_time() - t, out

    def skfem_form(mesh, materials):
        return sum(asm(linear_elasticity(*lame_parameters(E, nu)),
                       solid3d.vector_basis(mesh, 2, elements=mesh.subdomains[name]))
                   for name, (E, nu) in materials.items()).tocsr()

    print(f"\nassembly and solver, P2, {case.label()}, shear (two motions); CPU s, median of {repeats}")
    print(f"{'scale':>6} {'dofs':>8} {'asm skfem':>10} {'asm now':>8} {'x':>5} {'|dK|/|K|':>9} "
          f"{'AMG-CG':>8} {'Cholesky':>9} {'x':>5} {'|dx|/|x|':>9}")
    for scale in scales:
        mesh = build_mesh(case, scale, 2)
        materials = solid3d.subdomain_materials(case, False)
        with single_threaded_blas():
            old, new, amg, direct = [], [], [], []
            for _ in range(repeats):
                t, K0 = cpu(skfem_form, mesh, materials)
                old.append(t)
                t, K = cpu(solid3d.assemble_stiffness, mesh, materials, 2)
                new.append(t)
            basis = solid3d.vector_basis(mesh, 2)
            c = solid3d.load_constraints(basis, "shear", "free")
            xs = list(c.motions.values())
            for _ in range(repeats):
                t, xa = cpu(solve_constrained_many, K, [x.copy() for x in xs], c.D, basis, case.Rp, 1e-8, 0)
                amg.append(t)
                t, xd = cpu(solve_constrained_many, K, [x.copy() for x in xs], c.D, basis, case.Rp, 1e-8, 10**9)
                direct.append(t)
        dk = abs(K - K0).max() / abs(K0).max()
        dx = max(np.abs(a[0] - b[0]).max() / np.abs(b[0]).max() for a, b in zip(xa, xd))
        m = [statistics.median(v) for v in (old, new, amg, direct)]
        print(f"{scale:>6.3g} {K.shape[0]:>8d} {m[0]:>10.2f} {m[1]:>8.2f} {m[0] / m[1]:>5.1f} {dk:>9.1e} "
              f"{m[2]:>8.2f} {m[3]:>9.2f} {m[2] / m[3]:>5.1f} {dx:>9.1e}  (peak RSS "
              f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB)", flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="coarse ladder, one run each")
    ap.add_argument("--paper", action="store_true", help="also the paper's mesh recipe (P2, one run)")
    ap.add_argument("--solvers", action="store_true", help="only the assembly and solver against the old ones")
    args = ap.parse_args(argv)
    repeats = 1 if args.quick else args.repeats
    print(f"bench_solid3d: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}, "
          f"median of {repeats} run(s); times in seconds")
    if args.solvers:
        solvers([2.0, 1.0, 0.6] if not args.quick else [2.0], repeats)
        print(f"\nload average at the end {os.getloadavg()[0]:.1f}")
        return
    for name, case in CASES.items():
        ladder(name, case, QUICK_LADDER if args.quick else LADDER, repeats)
    if args.paper:
        print("\nThe paper's recipe (0.007 Rp in a fictive sphere about the contact, 0.07 Rp elsewhere), P2:")
        print(HEADER)
        m = measure(PAPER_CASE, 1.0, 2, 1, solid3d.PAPER_SIZES)
        print(row(2, 1.0, m, PAPER_CASE), flush=True)
        ladder("the same case on this project's graded meshes", PAPER_CASE, {2: [1.5, 1.0, 0.67, 0.44]}, 1)
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
