"""Throughput of ``bondcontact.stiffness`` (vectorised): the closed form and the atlas evaluator, pairs per second.

Targets (issue 14): formula >= 1e6 pairs/s, atlas >= 1e5 pairs/s.  Random equal pairs inside the packaged
atlas's domain, and for the atlas unequal radii too (Rj/Ri 1-4, half of them the larger sphere first); the median of ``--repeat`` calls after one warm-up (which loads the atlas and builds its
spline).  The rate of one call (every load it gives, the coupling included; the loads are named) is the one set against the target, on
CPU time (the machines this runs on are shared: wall time is printed too); for the formula each load's normalised
closed form alone follows.  ``compare_formula.py`` sets a change of the closed forms against the code before it.

    .venv/bin/python benchmarks/bench_stiffness.py [--pairs-formula 1000000] [--pairs-atlas 100000] [--atlas PATH]
"""

import argparse
import os
import statistics
import time

import numpy as np

import bondcontact
from bondcontact.surrogate.evaluator import load_atlas

TARGETS = {"formula": 1e6, "atlas": 1e5}
LOADS = ("normal", "torsion", "bending", "shear")


def pairs(n: int, ev, seed: int = 0, unequal: bool = False) -> dict:
    """``n`` random equal pairs where the atlas answers (inside its box, outside the cells it refuses); with
    ``unequal``, Rj/Ri drawn log-uniformly in [1, 4] where every load's unequal-radius factor answers too, the
    larger sphere given first for half of them."""
    rng = np.random.default_rng(seed)
    b = ev.bounds
    m = 4 * n
    lam, mr, gap = (np.exp(rng.uniform(np.log(b[k][0]), np.log(b[k][1]), m))
                    for k in ("bond_radius_ratio", "modulus_ratio", "gap_ratio"))
    nu = rng.uniform(*b["poisson"], m)
    ok = ev.covers(lam, mr, gap, nu)
    r = np.exp(rng.uniform(0.0, np.log(4.0), m)) if unequal else np.ones(m)
    if unequal:
        from bondcontact.surrogate.unequal import load_factor

        for load in (*LOADS, "coupling"):
            ok &= load_factor(None, load).covers(lam, mr, gap, nu, r)
            if load != "normal":
                ok &= load_atlas(None, load).covers(lam, mr, gap, nu)
    keep = np.flatnonzero(ok)[:n]
    lam, mr, gap, nu, r = lam[keep], mr[keep], gap[keep], nu[keep], r[keep]
    n = len(keep)
    R, E = rng.uniform(1e-4, 1e-2, n), rng.uniform(1e9, 1e11, n)
    swap = np.arange(n) % 2 == 1 if unequal else np.zeros(n, dtype=bool)
    ri, rj = np.where(swap, R * r, R), np.where(swap, R, R * r)
    return {"radius_i": ri, "radius_j": rj, "modulus_i": E, "bond_modulus": E / mr, "gap": gap * R,
            "bond_radius_ratio": lam, "poisson_i": nu}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs-formula", type=int, default=1_000_000)
    ap.add_argument("--pairs-atlas", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--atlas", default=None, help="atlas netCDF (default: the packaged one)")
    args = ap.parse_args()
    ev = load_atlas(args.atlas)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for method, n, unequal in (("formula", args.pairs_formula, False), ("atlas", args.pairs_atlas, False),
                               ("atlas", args.pairs_atlas, True)):
        x = pairs(n, ev, unequal=unequal)
        n = len(x["radius_i"])
        bondcontact.stiffness(**x, method=method, atlas=args.atlas)  # warm-up
        wall, cpu = [], []
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            out = bondcontact.stiffness(**x, method=method, atlas=args.atlas)
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        given = [load for load in LOADS if out["stiffness"][load]["value"] is not None]
        assert given and all(np.all(np.isfinite(out["stiffness"][load]["value"])) for load in given)
        rate_wall, rate_cpu = n / statistics.median(wall), n / statistics.median(cpu)
        label = f"{method}{', Rj/Ri 1-4' if unequal else ''}"
        print(f"{label:8s} {n:>9d} pairs ({', '.join(given)}): {rate_cpu:.3g} pairs/s CPU against the target "
              f"{TARGETS[method]:.0e} ({'met' if rate_cpu >= TARGETS[method] else 'NOT met'}), {rate_wall:.3g} pairs/s "
              "wall")
        if method == "formula":
            for load, rate in per_load(x, args.repeat).items():
                print(f"{'':8s} {'':>9s} {load:>12s} alone: {rate:.3g} pairs/s CPU (normalised closed form)")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


def per_load(x: dict, repeat: int) -> dict:
    """Pairs per second (CPU) of each load's normalised closed form alone, in the blocks ``stiffness`` uses."""
    from bondcontact.surrogate import closed_form as cf
    from bondcontact.surrogate import closed_form_lateral as cl
    from bondcontact.surrogate.api import formula_values, normalised_inputs

    v = normalised_inputs(**x)
    a = (v["bond_radius_ratio"], v["modulus_ratio"], v["gap_ratio"], v["poisson_i"], v["bond_poisson"])
    params = {"normal": [cf.constants()["closed_form"]["constants"][k] for k in cf.PARAMETER_NAMES]}
    params.update({load: cl.constants(load) for load in cl.LOADS})
    rates = {}
    for load, p in params.items():
        formula_values({load: p}, *a)  # warm-up
        cpu = []
        for _ in range(repeat):
            c0 = time.process_time()
            formula_values({load: p}, *a)
            cpu.append(time.process_time() - c0)
        rates[load] = len(a[0]) / statistics.median(cpu)
    return rates


if __name__ == "__main__":
    main()
